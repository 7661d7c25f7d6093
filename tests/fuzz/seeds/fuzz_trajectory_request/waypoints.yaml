# A keyframe chain with given times: rest at both ends, only positions in
# between (velocities and leans there are chosen by the optimizer). Stretched
# as a whole until the combined lean stays within 5 degrees.
lean_limit_deg: 5
keyframes:
  - {t: 0.0, x: [0.0, 0.0], v: [0, 0], lean: [0, 0], lean_rate: [0, 0], lean_accel: [0, 0]}
  - {t: 2.0, x: [1.0, 0.5]}
  - {t: 4.0, x: [2.0, 0.0]}
  - {t: 6.0, x: [3.0, 1.0]}
  - {t: 8.0, x: [3.0, 2.5], v: [0, 0], lean: [0, 0], lean_rate: [0, 0], lean_accel: [0, 0]}
