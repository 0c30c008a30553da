# The simulated Khepera-like robot (notes §7): drive geometry, encoder error model, IR sensors and the
# panoramic camera. Read by arena_sim (the truth), panorama_renderer (camera) and odometry (geometry).
format: view_graph_nav/robot
version: 1
drive:
  body_radius_m: 0.0275          # Ø 55 mm
  wheel_base_m: 0.053
  wheel_radius_m: 0.008
  ticks_per_m: 12000.0           # ≈ 12 pulses per mm
  max_wheel_speed_m_per_s: 0.15  # cruising is ≈ 0.04 m/s
  max_wheel_accel_m_per_s2: 1.0
encoders:
  # Systematic error: the paper's Khepera was calibrated (Borenstein & Feng 1996), so none by default.
  left_scale_error: 0.0
  right_scale_error: 0.0
  # Random error: per wheel, variance 1e-5 m² per metre rolled (σ ≈ 3.2 mm after 1 m); the odometry
  # node's motion model (config/odometry.yaml) is derived from this value.
  random_variance_per_m: 1.0e-5
ir:
  max_range_m: 0.05              # ≈ 1023 at contact → 0 at 5 cm
  aperture_deg: 30.0
  rays: 3
  exponent: 2.0
  min_gain: 0.3                  # a black surface answers at 30 % of a white one
  noise_fraction: 0.01
  max_value: 1023
  sensors:                       # [x_m, y_m, bearing_deg] in base_link; the order of IrReadings.values
    - [0.010, 0.024, 90.0]
    - [0.019, 0.017, 45.0]
    - [0.025, 0.006, 0.0]
    - [0.025, -0.006, 0.0]
    - [0.019, -0.017, -45.0]
    - [0.010, -0.024, -90.0]
    - [-0.024, -0.010, 180.0]
    - [-0.024, 0.010, 180.0]
camera:
  pixels: 72                     # 5° per pixel, counter-clockwise from forward
  azimuth_subrays: 4
  elevation_samples: 3
  height_m: 0.09
  elevation_min_deg: -10.0
  elevation_max_deg: 20.0
  blind_spot_width_deg: 0.0      # 15 for the Khepera's cable (§5.1)
  blind_spot_center_deg: 180.0
  noise_stddev: 2.0              # grey levels
