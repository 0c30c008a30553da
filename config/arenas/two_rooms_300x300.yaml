# Two rooms of 150 x 300 cm, split by a wall with one 24 cm doorway (at y 0.30 ... 0.54 m): the
# exploration must find the door to map the second room. Each room holds its own objects of different
# size, height and reflectance (some striped). Written by hand.
format: view_graph_nav/arena
version: 1
name: two_rooms_300x300
size_m: [3.0, 3.0]
wall: {height_m: 0.3, reflectance: 0.9}
floor_reflectance: 0.35
sky_reflectance: 0.6
start: {x_m: -0.75, y_m: -0.4, theta_rad: 0}
obstacles:
  # the dividing wall, x = 0, with the doorway between y = 0.30 and y = 0.54
  - {type: box, center_m: [0.0, -0.595], size_m: [0.04, 1.79], yaw_rad: 0.0, height_m: 0.3, reflectance: 0.6}
  - {type: box, center_m: [0.0, 1.02], size_m: [0.04, 0.96], yaw_rad: 0.0, height_m: 0.3, reflectance: 0.6}
  # left room
  - {type: box, center_m: [-1.05, 0.95], size_m: [0.20, 0.14], yaw_rad: 0.3, height_m: 0.15, pattern: {stripe_width_m: 0.04, reflectances: [0.8, 0.2]}}
  - {type: circle, center_m: [-0.45, 0.55], radius_m: 0.07, height_m: 0.22, reflectance: 0.15}
  - {type: box, center_m: [-1.10, -0.20], size_m: [0.12, 0.22], yaw_rad: -0.2, height_m: 0.10, reflectance: 0.75}
  - {type: circle, center_m: [-0.55, -1.05], radius_m: 0.09, height_m: 0.18, pattern: {stripe_width_m: 0.05, reflectances: [0.25, 0.7, 0.45]}}
  - {type: box, center_m: [-1.15, -1.10], size_m: [0.16, 0.16], yaw_rad: 0.6, height_m: 0.08, reflectance: 0.3}
  # right room
  - {type: box, center_m: [0.60, 1.05], size_m: [0.22, 0.12], yaw_rad: -0.4, height_m: 0.12, reflectance: 0.2}
  - {type: circle, center_m: [1.05, 0.40], radius_m: 0.06, height_m: 0.25, pattern: {stripe_width_m: 0.035, reflectances: [0.3, 0.85]}}
  - {type: box, center_m: [0.55, -0.30], size_m: [0.14, 0.14], yaw_rad: 0.2, height_m: 0.20, reflectance: 0.8}
  - {type: circle, center_m: [1.10, -0.95], radius_m: 0.10, height_m: 0.10, reflectance: 0.45}
  - {type: box, center_m: [0.50, -1.15], size_m: [0.10, 0.24], yaw_rad: 0.0, height_m: 0.16, pattern: {stripe_width_m: 0.05, reflectances: [0.15, 0.6]}}
