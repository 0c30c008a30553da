# arena_sim parameters (private namespace). arena_file and robot_file are set by launch/sim.launch.
step_s: 0.01                 # fixed physics step
real_time_factor: 1.0        # 1 = real time, N = N× faster, 0 = as fast as possible
seed: 1
encoder_rate_hz: 50.0
ir_rate_hz: 20.0
ground_truth_rate_hz: 50.0
cmd_vel_timeout_s: 0.5       # stop when no cmd_vel arrived for this long (sim time)
world_frame: world
base_frame: base_link
map_frame: map
publish_world_to_map: true   # static world → map at the start pose, for rviz only
