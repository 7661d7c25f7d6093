format: flatnav-primitives/1
robot: {ball_radius_m: 0.10580000000000001, ball_mass_kg: 1.4399999999999999, ball_inertia_kgm2: 0.017399999999999999, body_mass_kg: 51.659999999999997, body_inertia_kgm2: 12.59, body_com_height_m: 0.68999999999999995, gravity_mps2: 9.8100000000000005, footprint_radius_m: 0.25, lean_limit_rad: 0.08726641}
primitives:
  - id: 0
    start_velocity: [0, 0]
    end_velocity: [0, 0]
    displacement: [-0.5, 0]
    duration_s: 2.537812950, 0, 0, -7.9908944363355478e-15, 2.7968130527174726e-14, -3.7100581311558775e-14o 2.2117654243429526e-14, -4.9943090227099446e-15]
  - id: 7
    start_velocity: [0, 0]
    end_velocity: [-9.1484e7, -0.5]
    displacement: [0, -0.5]
    duration_s: 1
    cost: 1
    coeffic 0, 0, 0, 0, 0, 0]
