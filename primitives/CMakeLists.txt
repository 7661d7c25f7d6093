# primitives: the flat-output core of flatnav. The ballbot model and its flat
# map (state <-> S..S''''), nonic segments on unit time, the minimum-crackle
# equality-constrained QP, time scaling and lean-limit stretching, stopping
# trajectories, keyframe chains and primitive libraries. No file formats: those
# are in io. Everything else in flatnav builds on this library; it depends only
# on Eigen (math) and NLopt (the timing optimizer).
flatnav_library(primitives
  SOURCES
    src/robot_model.cpp
    src/flat_map.cpp
    src/segment.cpp
    src/segment_qp.cpp
    src/time_scaling.cpp
    src/planar_extrema.cpp
    src/keyframe.cpp
    src/chain.cpp
    src/auto_timing.cpp
    src/lattice.cpp
    src/stopping.cpp
    src/trajectory_sampling.cpp
    src/trajectory_request.cpp
    src/planar_frames.cpp
  PUBLIC Eigen3::Eigen
  PRIVATE ${NLOPT_LIBRARY})
target_include_directories(flatnav_primitives SYSTEM PRIVATE ${NLOPT_INCLUDE_DIR})
