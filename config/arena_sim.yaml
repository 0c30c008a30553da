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
hold_for_consumers: true      # hold /clock while a driving controller or the snapshot/odom stream lags (load)
max_command_lag_s: 0.15       # a driving controller answers within this (sim time; homing runs at 20 Hz)
max_stamp_lag_s: 0.3          # snapshot / odom stamps lag the clock by at most this (sim time)
consumer_wait_s: 2.0          # wall time to wait for a lagging consumer before giving it up (it stopped/died)
