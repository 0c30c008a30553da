# Three bands of 300 x 100 cm connected only by 16 cm gaps in the two barriers between them (lower
# barrier at y = -0.5 m with its gap at x = 0.80 m, upper barrier at y = 0.5 m with its gap at
# x = -0.80 m): the robot (55 mm) must find and pass the narrow passages. Objects of different size,
# height and reflectance in each band. Written by hand.
format: view_graph_nav/arena
version: 1
name: narrow_passages_300x300
size_m: [3.0, 3.0]
wall: {height_m: 0.3, reflectance: 0.9}
floor_reflectance: 0.35
sky_reflectance: 0.6
start: {x_m: 0.0, y_m: -1.0, theta_rad: 0}
obstacles:
  # lower barrier, gap x in [0.72, 0.88]
  - {type: box, center_m: [-0.385, -0.5], size_m: [2.21, 0.04], yaw_rad: 0.0, height_m: 0.25, reflectance: 0.55}
  - {type: box, center_m: [1.18, -0.5], size_m: [0.6, 0.04], yaw_rad: 0.0, height_m: 0.25, reflectance: 0.55}
  # upper barrier, gap x in [-0.88, -0.72]
  - {type: box, center_m: [-1.18, 0.5], size_m: [0.6, 0.04], yaw_rad: 0.0, height_m: 0.25, reflectance: 0.4}
  - {type: box, center_m: [0.385, 0.5], size_m: [2.21, 0.04], yaw_rad: 0.0, height_m: 0.25, reflectance: 0.4}
  # lower band
  - {type: circle, center_m: [-0.9, -1.05], radius_m: 0.08, height_m: 0.2, pattern: {stripe_width_m: 0.04, reflectances: [0.8, 0.2]}}
  - {type: box, center_m: [0.9, -1.15], size_m: [0.18, 0.12], yaw_rad: 0.3, height_m: 0.12, reflectance: 0.15}
  # middle band
  - {type: box, center_m: [0.2, 0.05], size_m: [0.14, 0.14], yaw_rad: 0.5, height_m: 0.18, pattern: {stripe_width_m: 0.05, reflectances: [0.25, 0.7, 0.45]}}
  - {type: circle, center_m: [1.2, 0.0], radius_m: 0.07, height_m: 0.1, reflectance: 0.75}
  - {type: circle, center_m: [-1.1, -0.1], radius_m: 0.06, height_m: 0.24, reflectance: 0.2}
  # upper band
  - {type: box, center_m: [0.6, 1.05], size_m: [0.2, 0.1], yaw_rad: -0.3, height_m: 0.14, pattern: {stripe_width_m: 0.035, reflectances: [0.3, 0.85]}}
  - {type: circle, center_m: [-0.3, 1.1], radius_m: 0.09, height_m: 0.16, reflectance: 0.5}
