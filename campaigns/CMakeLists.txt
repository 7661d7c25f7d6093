# campaigns: the closed-loop campaign. Seeded random trips over several maps, each planned, executed
# in the simulated ballbot with re-planning and pushes and checked from the log against the map, once
# per controller on the same trips; run whole or as one of N disjoint shards (the same trips and seeds
# however it is split), shards written losslessly and merged, and the whole summarized as a JSON line
# and a picture. The CLI's `flatnav campaign` and the Python module both run it. Builds on trips and io.
flatnav_library(campaigns
  SOURCES
    src/campaign.cpp
    src/shard_file.cpp
  PUBLIC flatnav::trips flatnav::io
  PRIVATE yaml-cpp)
