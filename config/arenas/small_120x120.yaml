# A small arena for the exploration rostest and quick runs: 120 x 120 cm, the white wall of the
# paper's setup, and six objects of different size, height and reflectance (three striped) near the
# walls, so that views differ across the floor and the free floor is one connected region around a
# central post. Written by hand.
format: view_graph_nav/arena
version: 1
name: small_120x120
size_m: [1.2, 1.2]
wall: {height_m: 0.3, reflectance: 0.9}
floor_reflectance: 0.35
sky_reflectance: 0.6
start: {x_m: -0.25, y_m: -0.25, theta_rad: 0}
obstacles:
  - {type: box, center_m: [0.42, 0.40], size_m: [0.12, 0.10], yaw_rad: 0.4, height_m: 0.14, pattern: {stripe_width_m: 0.04, reflectances: [0.8, 0.2]}}
  - {type: box, center_m: [-0.44, 0.38], size_m: [0.10, 0.12], yaw_rad: -0.3, height_m: 0.10, reflectance: 0.15}
  - {type: circle, center_m: [0.40, -0.42], radius_m: 0.06, height_m: 0.2, pattern: {stripe_width_m: 0.05, reflectances: [0.25, 0.7, 0.45]}}
  - {type: box, center_m: [-0.45, -0.48], size_m: [0.09, 0.09], yaw_rad: 0.0, height_m: 0.08, reflectance: 0.75}
  - {type: circle, center_m: [0.05, 0.05], radius_m: 0.05, height_m: 0.25, reflectance: 0.1}
  - {type: box, center_m: [0.0, 0.52], size_m: [0.14, 0.08], yaw_rad: 0.0, height_m: 0.12, pattern: {stripe_width_m: 0.035, reflectances: [0.3, 0.85]}}
