# A recovery: the robot moves at 0.8 m/s along x with a 2 degree lean along y.
# Stop within 4 s wherever it ends (final position free), with the lean
# stretched to stay within 5 degrees.
lean_limit_deg: 5
keyframes:
  - t: 0.0
    x: [0.0, 0.0]
    v: [0.8, 0.0]
    lean: [0.0, 0.0349066]
    lean_rate: [0.0, 0.0]
    lean_accel: [0.0, 0.0]
  - t: 4.0
    v: [0.0, 0.0]
    lean: [0.0, 0.0]
    lean_rate: [0.0, 0.0]
    lean_accel: [0.0, 0.0]
