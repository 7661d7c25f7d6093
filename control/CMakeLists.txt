# control: what a robot's control loop needs from a plan, apart from any simulator. The Reference
# (the trajectory to track, sampled or analytic, held before its start and after its end) and the
# DisturbanceDetector (when the measured state has left the reference far enough that the supervisor
# must act, with a velocity threshold above the sensor's noise floor). The navigator and the
# simulator both build on it; it builds on primitives only.
flatnav_library(control
  SOURCES
    src/reference.cpp
    src/disturbance.cpp
  PUBLIC flatnav::primitives)
