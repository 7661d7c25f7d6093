# A tiny project that uses an installed flatnav the way a robot stack would.
cmake_minimum_required(VERSION 3.25)
project(flatnav_consumer LANGUAGES CXX)
find_package(flatnav REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE flatnav::flatnav)
