# odometry parameters (private namespace). robot_file is set by launch/sim.launch.
#
# Motion model (notes §2, variances). It is applied to motion segments of segment_length_m or
# segment_angle_deg (see motion/path_integrator.h). The alphas below are derived from the simulated
# encoders' random error k = 1e-5 m²/m per wheel (config/robot.yaml), wheel base b = 0.053 m,
# L = 0.05 m and A = 20° = 0.349 rad, so that the published covariance is that of the simulated error:
#   straight: var(ds) = k·L/2       → alpha3 = k / (2L)     = 1.0e-4
#             var(dθ) = 2k·L / b²   → alpha2 = k / (b²·L)   = 0.0712
#   in place: var(dθ) = k·A / b     → alpha1 = k / (b·A)    = 5.4e-4
#             var(ds) = k·b·A / 4   → alpha4 = k·b / (4A)   = 3.8e-7
# For the paper's 10 % odometry noise use alpha1 = alpha3 = 0.01 (footnote 6).
alpha1: 5.4e-4
alpha2: 0.0712
alpha3: 1.0e-4
alpha4: 3.8e-7
segment_length_m: 0.05
segment_angle_deg: 20.0
odom_frame: odom
base_frame: base_link
publish_tf: true
max_plausible_wheel_speed_m_per_s: 1.0
