# trips: the navigator driven through the simulated ballbot, in lockstep (run_trip: plan from rest,
# follow, answer pushes, arrive or fall), and seeded random trips for campaigns. What `flatnav run`,
# `flatnav campaign`, the closed-loop tests and the benchmarks execute. Builds on nav and sim.
flatnav_library(trips
  SOURCES
    src/trip.cpp
    src/random_trips.cpp
  PUBLIC flatnav::nav flatnav::sim)
