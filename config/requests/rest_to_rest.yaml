# The paper's Fig. 2 motion: 2 m in 3 s, rest to rest. That needs more than
# 5 degrees of lean, so the time is stretched until the lean stays within it.
lean_limit_deg: 5
keyframes:
  - t: 0.0
    x: [0.0, 0.0]
    v: [0.0, 0.0]
    lean: [0.0, 0.0]
    lean_rate: [0.0, 0.0]
    lean_accel: [0.0, 0.0]
  - t: 3.0
    x: [2.0, 1.0]
    v: [0.0, 0.0]
    lean: [0.0, 0.0]
    lean_rate: [0.0, 0.0]
    lean_accel: [0.0, 0.0]
