# Benchmarks (Google Benchmark): the figures each issue names. Speed belongs
# here, never in unit tests. Run e.g. build/bench/bench_primitives.
add_executable(bench_primitives bench_primitives.cpp)
target_link_libraries(bench_primitives PRIVATE flatnav::io benchmark::benchmark)

add_executable(bench_maps bench_maps.cpp)
target_link_libraries(bench_maps PRIVATE flatnav::io benchmark::benchmark)
target_compile_definitions(bench_maps PRIVATE FLATNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE flatnav::sim benchmark::benchmark)

add_executable(bench_planner bench_planner.cpp)
target_link_libraries(bench_planner PRIVATE flatnav::planner flatnav::io benchmark::benchmark)
target_compile_definitions(bench_planner PRIVATE FLATNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The first call in a fresh process against a warm one (each sample a child process of its own).
add_executable(bench_cold bench_cold.cpp)
target_link_libraries(bench_cold PRIVATE flatnav::planner flatnav::io benchmark::benchmark)
target_compile_definitions(bench_cold PRIVATE FLATNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Not a Google Benchmark: the closed-loop campaign (scripts/closed-loop-campaign.sh runs it). It
# draws with the CLI's SVG helpers and reads options with CLI11.
add_executable(campaign campaign.cpp)
target_link_libraries(campaign PRIVATE flatnav::nav_testing flatnav_apps CLI11::CLI11)
target_compile_definitions(campaign PRIVATE FLATNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_closed_loop bench_closed_loop.cpp)
target_link_libraries(bench_closed_loop PRIVATE flatnav::nav_testing flatnav::io benchmark::benchmark)
target_compile_definitions(bench_closed_loop PRIVATE FLATNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Not a Google Benchmark: executed lean and tracking error against the plan, without pushes.
add_executable(tracking_on_plans tracking_on_plans.cpp)
target_link_libraries(tracking_on_plans PRIVATE flatnav::nav_testing flatnav::io)
target_compile_definitions(tracking_on_plans PRIVATE FLATNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(FLATNAV_BUILD_TESTS)
  # The campaign itself, on a small sample (tests/scripts/campaign_test.sh).
  add_test(NAME CampaignWritesItsSummaryAndPicture
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/scripts/campaign_test.sh $<TARGET_FILE:campaign>
                   ${CMAKE_BINARY_DIR}/campaign_test)
  set_tests_properties(CampaignWritesItsSummaryAndPicture PROPERTIES LABELS closed-loop)
endif()
