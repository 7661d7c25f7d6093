# planner: plans on maps with flat-output primitives. A* (weighted) over the
# primitive lattice (states: lattice cell and keyframe velocity), every
# primitive checked continuously against the clearance field, an admissible
# heuristic from a coarse grid distance field combined with a dynamic bound;
# then the keyframes found become one keyframe chain, re-timed for least time
# plus crackle within the lean and speed limits and re-checked, falling back
# to the primitives themselves where the smooth chain would cut a corner; the
# footprint's grid path and OMPL planners as other keyframe sources; rejoining
# a plan from a measured state, and the map-checked stop. Builds on primitives
# and maps.
add_library(flatnav_planner
  src/lattice_planner.cpp
  src/trajectory_builder.cpp
)
add_library(flatnav::planner ALIAS flatnav_planner)
target_include_directories(flatnav_planner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(flatnav_planner PUBLIC flatnav::primitives flatnav::maps)
target_sources(flatnav_planner PRIVATE src/ompl_planner.cpp src/replan.cpp)
# OMPL (libompl-dev): its CMake config sets variables only, so it is wrapped in an imported target
# (the same wrapper is made again by flatnavConfig.cmake for projects that use flatnav).
target_link_libraries(flatnav_planner PUBLIC flatnav::ompl)
