# reconstruction_driver parameters (private namespace). arena_file, robot_file and output_dir are set by
# launch/trajectory_reconstruction.launch; config/odometry.yaml is loaded into motion_model.
seed: 1                      # the paper's added odometry noise (footnote 6)
settle_s: 0.3                # after a move, before the node's snapshot counts (sim time)
move_timeout_s: 120.0        # sim time per move goal
start_radius_m: 0.05         # the spiral of Fig. 6 (right), centred on the start pose
turn_spacing_m: 0.10
max_radius_m: 0.40
node_spacing_m: 0.09         # a node every 9 cm along the spiral
odometry_noise_fraction: 0.1 # footnote 6: 10 % noise added to every odometry relation
landmark_radius_m: 0.5       # the global R of conditions a and b
max_link_distance_m: 0.16    # vision links to the previous turn only when closer (true distance)
