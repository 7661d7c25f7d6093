# Automatic timing: only the first keyframe has a time. flatnav chooses the
# segment durations (least time plus smoothness, within the robot's 5 degree
# lean and 1 m/s speed limits).
auto_time: true
smoothness_weight: 1.0
keyframes:
  - {t: 0.0, x: [0.0, 0.0], v: [0, 0], lean: [0, 0], lean_rate: [0, 0], lean_accel: [0, 0]}
  - {x: [1.5, 0.0]}
  - {x: [3.0, 1.0]}
  - {x: [3.0, 2.5]}
  - {x: [1.5, 3.5]}
  - {x: [0.0, 2.5]}
  - {x: [0.0, 1.0], v: [0, 0], lean: [0, 0], lean_rate: [0, 0], lean_accel: [0, 0]}
