# sim: the simulated ballbot that executes plans. The nonlinear planar model
# per axis (mass matrix in (theta, phi), Coriolis and gravity terms, viscous
# and smoothed Coulomb friction between ball and body) integrated with RK4 at
# several times the control rate; the cascaded controller (lean PID inside,
# position PD outside, plan lean as feed-forward), the inverse-dynamics
# controller of Section IV-A, an LQR balancer (discrete Riccati design) and
# feed-forward alone; pushes, and recovery by a
# stopping trajectory generated from the measured state. Builds on control
# (the reference it tracks, the disturbance detector of its recovery).
flatnav_library(sim
  SOURCES
    src/dynamics.cpp
    src/controllers.cpp
    src/lqr.cpp
    src/simulator.cpp
  PUBLIC flatnav::control)
