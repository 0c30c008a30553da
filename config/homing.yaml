# homing parameters (private namespace). robot_file is set by the launch file, and the odometry
# node's config/odometry.yaml is loaded into motion_model (only its alphas and segments are read).
method: warping              # or min-warping
seed: 3                      # obstacle avoidance's randomised durations
control_rate_hz: 20.0        # sim time
get_graph_service: get_graph # used for goals given as a view-graph node id
warping:                     # search grid (notes §1): 72 α × 72 ψ × 20 ρ in [0, 0.95]
  alpha_steps: 72
  psi_steps: 72
  rho_steps: 20
  rho_max: 0.95
  blur_sigma_px: 1.0
homing:
  landmark_distance_m: 0.5   # R of the equal-distance assumption: a step is k·ρ*·R
  step_gain: 0.5             # k
  max_step_m: 0.05
  success_distance_ratio: 0.0
  success_iterations: 2      # consecutive ρ* = 0 estimates end a trial with success
  max_iterations: 40
  reversal_step_factor: 1.0   # < 1: a home direction opposite to the last step's shortens the steps by this factor (1: undamped, the paper; README "Damped homing steps")
  converged_step_m: 0.0       # > 0: damped steps shorter than this end the trial with success (0: never)
  reverse_steps: true         # a home direction behind the robot is backed up to, not turned round to, unless the rear sensors see something (false: always turn, the paper; README "Reverse homing steps")
  step_deflection_m: 0.04     # > 0: the trial's own moves slide past something seen by one front flank only, up to this far per move, as move goals do (move/max_deflection_m); 0: they stop and the avoidance layer takes over (the paper; README "Sliding homing steps")
  max_avoidance_episodes: 3
  settle_s: 0.2
  snapshot_timeout_s: 2.0
move:
  drive_speed_m_per_s: 0.04
  max_turn_speed_rad_per_s: 1.5
  obstacle_threshold: 150.0  # raw IR counts in a front sector that stop a drive
  max_deflection_m: 0.04      # move goals: an obstacle on one front flank only shifts the line aside, up to this far, before it blocks (homing trials' steps never; 0: off, the paper; README)
avoidance:
  trigger_threshold: 150.0
  clear_threshold: 60.0
