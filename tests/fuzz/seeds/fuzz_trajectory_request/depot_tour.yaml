# The main job's tour of the open part of the bundled depot map
# (config/maps/depot.yaml), timed by flatnav within the 5 degree lean and
# 1 m/s speed limits. Positions in the map frame, metres.
auto_time: true
keyframes:
  - {t: 0.0, x: [2.5, 2.0], v: [0, 0], lean: [0, 0], lean_rate: [0, 0], lean_accel: [0, 0]}
  - {x: [6.0, 2.2]}
  - {x: [10.5, 5.5]}
  - {x: [11.0, 9.5]}
  - {x: [8.0, 13.2]}
  - {x: [4.0, 10.5]}
  - {x: [3.0, 6.5], v: [0, 0], lean: [0, 0], lean_rate: [0, 0], lean_accel: [0, 0]}
