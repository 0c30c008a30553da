# explorer parameters (private namespace) and the planner of `vgn explore` (section `planner`).
# launch/exploration.launch loads config/odometry.yaml into motion_model (the planner's relative path
# integrator; only its alphas and segments are read) and sets seed. The explore goal's budgets
# (max_nodes, max_time_s) replace planner.max_nodes / planner.max_time_s.
seed: 4                        # the planner's random exploration steps (the launch sets seed + 3)
settle_s: 0.3                  # after a move or homing trial, before the view counts (sim time)
move_timeout_s: 120.0          # sim time per move goal, then cancelled (a failed move)
home_timeout_s: 600.0          # sim time per homing trial, then cancelled (a failed trial)
snapshot_timeout_s: 10.0       # sim time to wait for a settled snapshot before the goal ends (no_snapshot)
service_wait_s: 2.0            # wall time a mapper call waits for a service that is not advertised
state_rate_hz: 2.0             # ~state, route, ~focus_region and feedback while a request runs (wall)
coverage_radius_m: 0.25        # feedback coverage_estimate_m2: area within this of the node positions
coverage_cell_m: 0.02
map_frame: map
add_node_service: add_node
add_relation_service: add_relation
mark_edge_service: mark_edge
get_graph_service: get_graph
localize_service: localize
recalibrate_service: recalibrate
optimize_service: optimize
navigate_timeout_s: 3600.0     # sim time per navigate goal, then it ends with time_limit
# The navigate action's route planner and follower and the routes of `vgn routes` (paper §5.2, Figs 10-11).
routes:
  max_shortcut_distance_m: 0.6     # shortcuts (Fig. 10c) link nodes at most this far apart (blind legs)
  shortcut_links: all              # nearest: one link per added node (the paper's letter); all: every pair within
  leg_variance_per_m_m2: 0.0001    # predicted position variance of a leg of length L: a*L + b*L^2 ...
  leg_variance_per_m2: 0.01        # ... b (heading uncertainty at the leg's start)
  variance_weight_per_m: 25.0      # leg weight = L + this * predicted variance
  max_goal_distance_m: 0.3         # a goal position farther than this from every node is off the map
  max_replans: 6                   # replans after avoidance or failed legs, then replan_limit
  failed_leg_sector_deg: 30.0      # a failed leg blocks the shortcuts from its start within this of its bearing
  max_localize_attempts: 4         # homing trials to re-localise after a failed leg, then lost
  localize_similarity: 0.85        # d_corr a localisation candidate must reach (else the nearest node)
  localize_radius_m: 0.2           # first localisation region around the estimate (doubles every attempt)
  localize_mahalanobis2: 5.99
  localize_choice: nearest         # of the candidates above localize_similarity: the nearest to the estimate, or the most similar (similarity)
planner:
  # route learning (paper §4; notes §6/§7)
  min_node_distance_m: 0.12        # d_min
  max_node_distance_m: 0.30        # d_max: a node is always recorded this far from the last one
  dissimilarity_threshold: 0.15    # 1 - d_corr to the leg's start node that records a node beyond d_min
  turn_after_node_deg: 85.0        # beta of Fig. 5b, always counter-clockwise
  extendable_angle_deg: 100.0      # largest open angle that makes a node extendable
  min_leg_gap_deg: 40.0            # a beta-turned leg keeps this much from the node's other edges
  max_extensions_per_node: 6
  max_failed_extensions: 3         # extension legs from a node that found nothing new (blocked, or a known node), then not extendable (0: off, the paper)
  max_bypass_steps: 0              # a leg blocked before it recorded a node steps aside along the obstacle and drives on, this many times, before it is a dead end (0: off, the paper)
  bypass_step_m: 0.08              # how far each step aside goes (at right angles to the leg)
  # route integration
  recognition_similarity: 0.92     # d_corr to a focus-region node that starts a homing trial
  recognition_margin: 0.01         # ... and beats the leg's start node by this much
  min_recognition_distance_m: 0.06
  focus_mahalanobis2: 5.99         # 95 % region of the leg covariance
  focus_base_radius_m: 0.20
  # re-localisation
  localize_similarity: 0.85
  max_localize_attempts: 6         # one homing trial each; the region's radius doubles every attempt
  max_lost_nodes: 3                # attempts used up, no obstacle within max_record_proximity: record a node here, linked by the odometry since the last node, and explore on, this many times without a homing success between (0: off: `lost`, the paper)
  max_clearance_moves: 3           # lost nodes: an obstacle within max_record_proximity: turn away from what the IR sees, drive escape_distance_m, look again, this many times before `lost` (0: off; README)
  localize_choice: nearest         # of the candidates above localize_similarity: the nearest to the estimate, or the most similar (similarity)
  optimize_every_nodes: 10         # batch optimisation of the whole graph every this many nodes (0: relaxation only)
  optimize_method: se2
  escape_distance_m: 0.08          # after a trial ended by repeated avoidance: turn by escape_turn_deg, drive this far
  escape_turn_deg: 0.0             # 0: drive on (the trial's last avoidance episode left the robot facing open space); 180: turn round
  max_escape_distance_m: 0.32      # each further such trial in a row drives escape_distance_m farther, up to this
  escape_retry_turns: 3            # an escape blocked by an obstacle turns 90 deg further and drives again, this many times (0: off)
  max_record_proximity: 60.0       # raw IR counts above which no node is recorded (keeps nodes clear of obstacles)
  odometry_return_m: 0.0           # > 0: a leg blocked within this of its node goes back by odometry and recalibrates by the view's upsilon there, no homing trial (0: off, the paper; measured in the README, not kept)
  straight_on_after_blocked_turn_m: 0.0  # > 0: the beta-turned leg of a node just recorded, blocked within this of it, drives on the way the robot came as the same leg (0: off, the paper; measured in the README, not kept)
  # route following (exploration steps drawn at a node that cannot be extended)
  retry_failed_edges: true         # no extendable node left over traversable edges: route over failed edges too before the straight line; a success there restores the edge (false: off, the paper)
  focus_hops: 4
  p_close_loop: 0.3
  p_extend: 0.4
  p_verify: 0.1
  p_refine: 0.2
  loop_distance_m: 0.35
  refine_angle_deg: 70.0
  heading_offset_stddev_deg: 1.44  # of the heading offset upsilon (5 deg pixels / sqrt(12))
  homing_position_stddev_m: 0.01   # per axis, where a successful trial leaves the robot (measured: 1.5 cm rms); 0: not modelled
  recalibration_gate_sigma: 0.0    # > 0: ... or turn it by more than this many sd of the expected error (from the node the heading came from: relative variance, upsilons, drift; 0: off; README)
  weak_success_similarity: 0.95    # a success whose last view matched below this similarity ...
  max_weak_success_offset_m: 0.15  # ... and that ended farther than this from the node by the pose estimate is a look-alike, refused (0: off, the paper; README "Weak successes")
  max_recalibration_turn_deg: 90.0 # a homing success that would turn the heading estimate more is a false recognition (0: off, the paper)
  max_extension_heading_stddev_deg: 0.0  # > 0: a node whose heading sd (eq. 18 over the planner's measurements) exceeds this is first linked by a loop to a node known twice as well (0: off, the paper; 3 is measured in the README)
  recalibration: reset             # reset: heading = phi_n + upsilon (paper, eq. 15); fused: weighed against the robot's own heading by variances
  # budgets (0 = none)
  max_nodes: 0
  max_time_s: 0.0
