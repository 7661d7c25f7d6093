# A rest-to-rest run of 1 m in 2 s (the paper ran 0.5-2 m). That needs more than
# 5 degrees of lean, so the time is stretched until the lean stays within it.
lean_limit_deg: 5
keyframes:
  - t: 0.0
    x: [0.0, 0.0]
    v: [0.0, 0.0]
    lean: [0.0, 0.0]
    lean_rate: [0.0, 0.0]
    lean_accel: [0.0, 0.0]
  - t: 2.0
    x: [1.0, 0.0]
    v: [0.0, 0.0]
    lean: [0.0, 0.0]
    lean_rate: [0.0, 0.0]
    lean_accel: [0.0, 0.0]
