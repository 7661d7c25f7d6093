# nav: the navigation layer, above the planner and the simulation. The
# Navigator owns the plan and answers each control step: the reference to
# track and the lean command limit, and, when the robot is pushed or drifts
# (the sim's disturbance detector), a new plan: it rejoins the plan by one
# regenerated segment, or stops by a map-checked stopping trajectory and then
# searches again from rest. run_trip drives it through the simulated ballbot,
# as `flatnav run` and the closed-loop campaign do. Builds on planner and sim.
flatnav_library(nav
  SOURCES
    src/navigator.cpp
    src/planning_worker.cpp
  PUBLIC flatnav::planner flatnav::sim Threads::Threads)

add_library(flatnav_nav_testing testing/src/random_trips.cpp)
add_library(flatnav::nav_testing ALIAS flatnav_nav_testing)
target_include_directories(flatnav_nav_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/testing/include)
target_link_libraries(flatnav_nav_testing PUBLIC flatnav::nav)
