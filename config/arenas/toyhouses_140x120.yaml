# The robotic setup of Huebner & Mallot 2007, section 5.1 (Fig. 6): a 140 x 120 cm arena with a white
# wall (reflectance 0.9, 30 cm high) and ten toy houses (boxes 8-12 cm, 6-15 cm high) near the walls
# and corners. Windows, doors and roofs are approximated by grey stripe patterns along each house's
# outline; the white sockets of the real setup are not modelled. The disc of radius 0.5 m around the
# start pose at the centre is free, so that the trajectory-reconstruction spiral (radius up to about
# 45 cm) fits. Houses either touch a wall or leave at least 8 cm to it. Written by hand.
format: view_graph_nav/arena
version: 1
name: toyhouses_140x120
size_m: [1.4, 1.2]
wall: {height_m: 0.3, reflectance: 0.9}
floor_reflectance: 0.35
sky_reflectance: 0.6
start: {x_m: 0, y_m: 0, theta_rad: 0}
obstacles:
  - {type: box, center_m: [0.55, 0.45], size_m: [0.1, 0.1], yaw_rad: 0.3, height_m: 0.12, pattern: {stripe_width_m: 0.05, reflectances: [0.8, 0.25]}}
  - {type: box, center_m: [-0.55, 0.45], size_m: [0.12, 0.09], yaw_rad: -0.2, height_m: 0.09, pattern: {stripe_width_m: 0.035, reflectances: [0.3, 0.3, 0.75]}}
  - {type: box, center_m: [-0.55, -0.45], size_m: [0.09, 0.11], yaw_rad: 0.5, height_m: 0.15, pattern: {stripe_width_m: 0.04, reflectances: [0.15, 0.6]}}
  - {type: box, center_m: [0.55, -0.45], size_m: [0.11, 0.08], yaw_rad: -0.6, height_m: 0.07, pattern: {stripe_width_m: 0.0475, reflectances: [0.7, 0.7, 0.2, 0.45]}}
  - {type: box, center_m: [0.57, 0.02], size_m: [0.08, 0.12], yaw_rad: 0, height_m: 0.1, pattern: {stripe_width_m: 0.05, reflectances: [0.2, 0.2, 0.85]}}
  - {type: box, center_m: [-0.57, -0.03], size_m: [0.09, 0.1], yaw_rad: 0.1, height_m: 0.13, pattern: {stripe_width_m: 0.038, reflectances: [0.55, 0.1]}}
  - {type: box, center_m: [0.22, 0.555], size_m: [0.12, 0.09], yaw_rad: 0, height_m: 0.06, pattern: {stripe_width_m: 0.042, reflectances: [0.85, 0.35, 0.85]}}
  - {type: box, center_m: [-0.2, -0.555], size_m: [0.1, 0.09], yaw_rad: 0, height_m: 0.11, pattern: {stripe_width_m: 0.038, reflectances: [0.4, 0.8]}}
  - {type: box, center_m: [-0.25, 0.555], size_m: [0.1, 0.09], yaw_rad: 0, height_m: 0.08, pattern: {stripe_width_m: 0.0475, reflectances: [0.25, 0.65, 0.65, 0.1]}}
  - {type: box, center_m: [0.24, -0.555], size_m: [0.09, 0.09], yaw_rad: 0, height_m: 0.14, pattern: {stripe_width_m: 0.045, reflectances: [0.6, 0.2]}}
