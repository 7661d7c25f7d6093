# The default lattice of `flatnav primitives` (the same values are built in).
resolution_m: 0.1                 # grid of keyframe positions, m
speeds_mps: [0.0, 0.3, 0.6, 0.9]  # keyframe speeds; 0.9 of the 1 m/s limit leaves room for the lean coupling
directions: 16                    # keyframe headings of the velocity (the ballbot is omnidirectional)
durations_s: [1.0, 2.0, 4.0]      # nominal durations: displacement = mean velocity x duration, on the grid
rest_steps_m: [0.2, 0.5, 1.0]     # rest-to-rest steps in every direction
lean_limit_deg: 5
speed_limit_mps: 1.0
