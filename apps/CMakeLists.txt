# apps: the `flatnav` command-line tool. Each command lives in its own file
# and takes a plain options struct; main.cpp is the only place CLI11 appears
# (it is costly to compile). Plots (SVG) are written here, at the edge.
add_library(flatnav_apps
  trajectory_command.cpp
  svg_plot.cpp
  json_line.cpp
  common.cpp
  map_command.cpp
  map_view.cpp
  raster.cpp
  simulate_command.cpp
  primitives_command.cpp
  plan_command.cpp
  run_command.cpp
  trip_bag.cpp
)
target_include_directories(flatnav_apps PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(flatnav_apps PRIVATE FLATNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
find_package(PNG REQUIRED)
target_link_libraries(flatnav_apps PUBLIC flatnav::primitives flatnav::maps flatnav::sim flatnav::io flatnav::planner flatnav::nav PRIVATE PNG::PNG)

add_executable(flatnav main.cpp)
target_link_libraries(flatnav PRIVATE flatnav_apps CLI11::CLI11)
set_target_properties(flatnav PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
