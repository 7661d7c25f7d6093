# The CMU ballbot (public model files of the CMU Microdynamic Systems Lab).
# SI units, radians. These are also flatnav's built-in defaults.
name: CMU ballbot
ball_radius_m: 0.1058
ball_mass_kg: 2.44
ball_inertia_kgm2: 0.0174
body_mass_kg: 51.66
body_inertia_kgm2: 12.59        # about the body's centre of mass
body_com_height_m: 0.69         # above the ball centre
gravity_mps2: 9.81
footprint_radius_m: 0.25
height_m: 1.5
lean_limit_rad: 0.087266462599716479            # 5 degrees
emergency_lean_limit_rad: 0.17453292519943295   # 10 degrees, recovery only
speed_limit_mps: 1.0
control_rate_hz: 500
viscous_friction_nms: 3.68
coulomb_friction_nm: 3.82
max_torque_nm: 150            # assumed: room over the ball-body friction (~55 N m at 1.5 m/s)
# Controller design knobs; sim turns them into gains by pole placement on the linearized model.
balancer_bandwidth_radps: 12        # inner lean PID, triple pole
position_bandwidth_radps: 1.2       # outer position PD, below the non-minimum-phase zero (~2.9 rad/s)
position_damping_ratio: 0.9
inverse_dynamics_bandwidth_radps: 2.0
torque_feedforward: 1.0          # cascaded: share of the plan's torque (Eq. 19) added to the lean PID's
# LQR balancer (--controller lqr): Bryson scales, Q = diag(1/scale^2) on the errors of ball position,
# velocity, lean and lean rate, R = 1/scale^2 on the torque. Smaller is tighter (and leans more when pushed).
lqr_position_m: 0.07
lqr_velocity_mps: 0.3
lqr_lean_rad: 0.005
lqr_lean_rate_radps: 0.05
lqr_torque_nm: 10
