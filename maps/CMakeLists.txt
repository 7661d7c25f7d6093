# maps: the worlds flatnav plans in. A 2-D occupancy grid (its readers, ROS
# map_server, Moving AI and OctoMap, are in io), the exact Euclidean clearance field, the round-footprint check,
# continuous collision checking of flat-output trajectories (stepping by the
# clearance, never by a fixed step), the 8-connected grid distance field, and
# the footprint grid with its lazy goal distance that the planner's heuristic
# and grid paths use, and the obstacle layer that a range sensor marks and clears over a
# static map. Builds on primitives (segments and chains).
flatnav_library(maps
  SOURCES
    src/occupancy_grid.cpp
    src/clearance.cpp
    src/collision.cpp
    src/distance_field.cpp
    src/footprint_grid.cpp
    src/generated_map.cpp
    src/obstacle_layer.cpp
  PUBLIC flatnav::primitives
  PRIVATE Threads::Threads)
