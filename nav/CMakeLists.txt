# nav: the navigation layer, above the planner and the control layer, apart from any simulator. The
# Navigator owns the plan and answers each control step: the reference to track and the lean command
# limit, and, when the robot is pushed or drifts (the control layer's disturbance detector), a new
# plan: it rejoins the plan by one regenerated segment, or stops by a map-checked stopping trajectory
# and plans on from the moving stop. Its searches run on the PlanningWorker's thread. Builds on
# planner and control.
flatnav_library(nav
  SOURCES
    src/navigator.cpp
    src/planning_worker.cpp
  PUBLIC flatnav::planner flatnav::control Threads::Threads)
