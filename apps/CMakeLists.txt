# apps: the `flatnav` command-line tool. Each command lives in its own file and takes a plain options
# struct; main.cpp is the only place CLI11 appears (it is costly to compile). Commands parse and check
# options, call the libraries and print: every file format and picture is io's.
add_library(flatnav_apps
  common.cpp
  trajectory_command.cpp
  map_command.cpp
  simulate_command.cpp
  primitives_command.cpp
  plan_command.cpp
  run_command.cpp
  campaign_command.cpp
)
target_include_directories(flatnav_apps PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(flatnav_apps PRIVATE FLATNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(flatnav_apps PUBLIC flatnav::io flatnav::planner flatnav::trips flatnav::campaigns)

add_executable(flatnav main.cpp)
target_link_libraries(flatnav PRIVATE flatnav_apps CLI11::CLI11)
set_target_properties(flatnav PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
