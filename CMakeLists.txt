# flatnav: flat-output trajectory generation and navigation for the ballbot.
# One library target per top-level folder; folders depend one way:
# primitives <- (maps, sim) <- planner <- apps.
cmake_minimum_required(VERSION 3.25)
project(flatnav VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FLATNAV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FLATNAV_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(octomap 1.9 REQUIRED)
# NLopt (libnlopt-dev): Debian ships two CMake configs of that name, so find the C library directly.
find_library(NLOPT_LIBRARY nlopt REQUIRED)
find_path(NLOPT_INCLUDE_DIR nlopt.h REQUIRED)

add_subdirectory(primitives)
add_subdirectory(maps)
add_subdirectory(sim)
add_subdirectory(planner)
add_subdirectory(apps)

if(FLATNAV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(FLATNAV_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
