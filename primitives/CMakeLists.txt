# primitives: the flat-output core of flatnav. The ballbot model and its flat
# map (state <-> S..S''''), nonic segments on unit time, the minimum-crackle
# equality-constrained QP, time scaling and lean-limit stretching, stopping
# trajectories, keyframe chains and primitive libraries. No file formats: those
# are in io. Everything else in flatnav builds on this library; it depends only
# on Eigen (math) and NLopt (the closed loop's timing optimizer).
flatnav_library(primitives
  SOURCES
    src/robot_model.cpp
    src/robot.cpp
    src/flat_map.cpp
    src/segment.cpp
    src/segment_qp.cpp
    src/time_scaling.cpp
    src/planar_extrema.cpp
    src/keyframe.cpp
    src/chain.cpp
    src/chain_value.cpp
    src/chain_limits.cpp
    src/auto_timing.cpp
    src/timing_sqp.cpp
    src/timing_penalty.cpp
    src/lattice.cpp
    src/stopping.cpp
    src/trajectory_sampling.cpp
    src/trajectory_request.cpp
    src/planar_frames.cpp
  PUBLIC Eigen3::Eigen
  PRIVATE ${NLOPT_LIBRARY})
target_include_directories(flatnav_primitives SYSTEM PRIVATE ${NLOPT_INCLUDE_DIR})

# The QP's constant tables as constant data: generated once by the build, compiled into the library.
# The builder is its own (internal) library: the generator and the test of its tables link it.
add_library(flatnav_qp_table_builder STATIC src/qp_table_builder.cpp)
target_include_directories(flatnav_qp_table_builder PUBLIC include src)
target_link_libraries(flatnav_qp_table_builder PUBLIC Eigen3::Eigen)
add_executable(flatnav_generate_qp_tables tools/generate_qp_tables.cpp)
target_link_libraries(flatnav_generate_qp_tables PRIVATE flatnav_qp_table_builder)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/qp_tables.cpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
  COMMAND flatnav_generate_qp_tables ${CMAKE_CURRENT_BINARY_DIR}/generated/qp_tables.cpp
  DEPENDS flatnav_generate_qp_tables
  COMMENT "Generating the QP's constant tables")
target_sources(flatnav_primitives PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/qp_tables.cpp)
target_include_directories(flatnav_primitives PRIVATE src)
