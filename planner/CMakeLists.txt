# planner: plans on maps with flat-output primitives. A* (weighted) over the
# primitive lattice (states: lattice cell and keyframe velocity), every
# primitive checked continuously against the clearance field, a heuristic from
# a coarse grid distance field combined with a dynamic bound (admissible up to
# the blocks' discretization and the clearance cost's ends);
# then the keyframes found become one keyframe chain, re-timed for least time
# plus crackle within the lean and speed limits and re-checked, falling back
# to the primitives themselves where the smooth chain would cut a corner; the
# footprint's grid path and OMPL planners as other keyframe sources; rejoining
# a plan from a measured state, and the map-checked stop. Builds on primitives
# and maps.
flatnav_library(planner
  SOURCES
    src/lattice_planner.cpp
    src/grid_keyframes.cpp
    src/trajectory_builder.cpp
    src/ompl_planner.cpp
    src/replan.cpp
    src/planning_problem.cpp
    src/margin.cpp
    src/time_optimal.cpp
  # flatnav::ompl wraps OMPL in an imported target (cmake/flatnavOmpl.cmake): OMPL's own CMake config
  # sets variables only; flatnavConfig.cmake makes the same wrapper for projects that use flatnav.
  PUBLIC flatnav::primitives flatnav::maps flatnav::ompl)
target_include_directories(flatnav_planner PRIVATE src)
