# Tests mirror the modules: tests/primitives for the flat-output core,
# tests/apps for the real `flatnav` executable. Run with ctest.
include(GoogleTest)
# Every test may read the repository (requests, robots, tests/data/maps): never anything beside it.
add_compile_definitions(FLATNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Tests that run the real `flatnav` executable.
function(flatnav_cli_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE flatnav::io GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE FLATNAV_EXE="$<TARGET_FILE:flatnav>")
  add_dependencies(${name} flatnav)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30)
endfunction()

function(flatnav_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE flatnav::io GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30)
endfunction()

flatnav_test(test_primitives
  primitives/test_robot_model.cpp
  primitives/test_flat_map.cpp
  primitives/test_segment.cpp
  primitives/test_segment_qp.cpp
  primitives/test_time_scaling.cpp
  primitives/test_chain.cpp
  primitives/test_auto_timing.cpp
  primitives/test_lattice.cpp
  primitives/test_bernstein.cpp
  primitives/test_planar_extrema.cpp
  primitives/test_trajectory_request.cpp
  primitives/test_planar_frames.cpp
  primitives/test_trajectory_sampling.cpp
)

# The solve must not touch the heap: the library itself, in an executable that counts allocations.
add_executable(test_qp_no_allocation primitives/test_qp_no_allocation.cpp)
target_link_libraries(test_qp_no_allocation PRIVATE flatnav::primitives GTest::gtest_main)
gtest_discover_tests(test_qp_no_allocation DISCOVERY_TIMEOUT 30)

# The QP's compiled tables are the builder's, to the bit (the builder the generator links too).
add_executable(test_qp_tables primitives/test_qp_tables.cpp)
target_link_libraries(test_qp_tables PRIVATE flatnav_qp_table_builder flatnav::primitives GTest::gtest_main)
gtest_discover_tests(test_qp_tables DISCOVERY_TIMEOUT 30)

# A reused chain solver must not touch the heap: its own executable, which counts every allocation.
add_executable(test_chain_no_allocation primitives/test_chain_no_allocation.cpp)
target_link_libraries(test_chain_no_allocation PRIVATE flatnav::primitives GTest::gtest_main)
gtest_discover_tests(test_chain_no_allocation DISCOVERY_TIMEOUT 30)

flatnav_cli_test(test_cli apps/test_trajectory_cli.cpp)

# The I/O edge: every reader and writer, and what each does with bad input.
add_executable(test_io io/test_io.cpp io/test_map_readers.cpp io/test_rosbag.cpp io/test_map_cache.cpp)
target_link_libraries(test_io PRIVATE flatnav::io octomap octomath GTest::gtest_main)
gtest_discover_tests(test_io DISCOVERY_TIMEOUT 30)

add_executable(test_maps
  maps/test_clearance.cpp
  maps/test_clearance_update.cpp
  maps/test_obstacle_layer.cpp
  maps/test_collision.cpp
  maps/test_distance_field.cpp
  maps/test_footprint_grid.cpp
  maps/test_radix_heap.cpp
)
target_link_libraries(test_maps PRIVATE flatnav::io GTest::gtest_main)
gtest_discover_tests(test_maps DISCOVERY_TIMEOUT 30)

flatnav_cli_test(test_map_cli apps/test_map_cli.cpp)

add_executable(test_sim sim/test_dynamics.cpp sim/test_closed_loop.cpp sim/test_lqr.cpp)
target_link_libraries(test_sim PRIVATE flatnav::sim GTest::gtest_main)
gtest_discover_tests(test_sim DISCOVERY_TIMEOUT 30)

flatnav_cli_test(test_simulate_cli apps/test_simulate_cli.cpp)

flatnav_cli_test(test_primitives_cli apps/test_primitives_cli.cpp)

add_executable(test_planner planner/test_lattice_planner.cpp planner/test_ompl_planner.cpp planner/test_replan.cpp
               planner/test_hard_cases.cpp planner/test_trajectory_builder.cpp planner/test_margin.cpp
               planner/test_time_optimal.cpp)
target_link_libraries(test_planner PRIVATE flatnav::planner flatnav::io GTest::gtest_main)
gtest_discover_tests(test_planner DISCOVERY_TIMEOUT 30)
flatnav_cli_test(test_plan_cli apps/test_plan_cli.cpp)

# cmake --install, then another project's find_package(flatnav) + flatnav::flatnav builds and runs.
# With the Python module, `import flatnav` from the prefix plans too.
add_test(NAME InstallAndConsume COMMAND bash ${PROJECT_SOURCE_DIR}/tests/consumer/run.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                                        $<IF:$<BOOL:${FLATNAV_BUILD_PYTHON}>,python,no-python>)

# The closed-loop suite: seeded random trips, planned, simulated with re-planning, checked against the map.
add_executable(test_closed_loop_trips nav/test_closed_loop_trips.cpp nav/test_navigator.cpp)
target_link_libraries(test_closed_loop_trips PRIVATE flatnav::trips flatnav::io GTest::gtest_main)
gtest_discover_tests(test_closed_loop_trips DISCOVERY_TIMEOUT 30 PROPERTIES LABELS closed-loop)
# The navigator on a real clock, with its planning worker (a ThreadSanitizer build runs these too).
add_executable(test_nav nav/test_planning_worker.cpp)
target_link_libraries(test_nav PRIVATE flatnav::nav flatnav::io GTest::gtest_main)
gtest_discover_tests(test_nav DISCOVERY_TIMEOUT 30 PROPERTIES LABELS nav)
flatnav_cli_test(test_run_cli apps/test_run_cli.cpp)
flatnav_cli_test(test_bad_input_table apps/test_bad_input_table.cpp)

# scripts/check-deps.sh on this build: passes as installed, names libboost_serialization.so without its package.
add_test(NAME CheckDepsCatchesMissingPackage
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/scripts/check_deps_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
flatnav_cli_test(test_output_files apps/test_output_files.cpp)

# `flatnav campaign` end to end, on a small sample (tests/scripts/campaign_test.sh).
add_test(NAME CampaignWritesItsSummaryAndPicture
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/scripts/campaign_test.sh $<TARGET_FILE:flatnav>
                 ${CMAKE_BINARY_DIR}/campaign_test)
set_tests_properties(CampaignWritesItsSummaryAndPicture PROPERTIES LABELS closed-loop)

# The Python module's tests (pytest, tests/python) and its example, against the build tree's package.
if(FLATNAV_BUILD_PYTHON)
  add_test(NAME PythonModule
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(PythonModule PROPERTIES LABELS python
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;FLATNAV_SOURCE_DIR=${PROJECT_SOURCE_DIR};FLATNAV_CLI=$<TARGET_FILE:flatnav>;MPLBACKEND=Agg")
endif()
