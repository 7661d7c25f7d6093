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
target_compile_definitions(bench_cold PRIVATE FLATNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                              FLATNAV_CLI_PATH="$<TARGET_FILE:flatnav>")
add_dependencies(bench_cold flatnav)

add_executable(bench_closed_loop bench_closed_loop.cpp)
target_link_libraries(bench_closed_loop PRIVATE flatnav::trips flatnav::io benchmark::benchmark)
target_compile_definitions(bench_closed_loop PRIVATE FLATNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Not a Google Benchmark: executed lean and tracking error against the plan, without pushes.
add_executable(tracking_on_plans tracking_on_plans.cpp)
target_link_libraries(tracking_on_plans PRIVATE flatnav::trips flatnav::io)
target_compile_definitions(tracking_on_plans PRIVATE FLATNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
