# exploration_client parameters (private namespace). arena_file, robot_file, output_dir, max_nodes,
# max_time_s and seed are set by launch/exploration.launch.
sim_time_limit_s: 50000.0      # safety net: cancel the goal and write what there is
trajectory_sample_s: 0.5       # sim time between trajectory samples
server_wait_s: 120.0           # wall time to wait for the explore action and save_graph
save_graph_service: save_graph
map_frame: map
odom_frame: odom
