# graph_mapper parameters (private namespace).
map_frame: map
odom_frame: odom
tf_rate_hz: 20.0              # map → odom publication rate (sim time)
tf_future_s: 0.1              # the correction is stamped this far ahead, as REP-105 localizers do
move_threshold_m: 1.0e-4      # relaxation: a node that moved more queues its neighbours (eq. 19)
total_move_threshold_m: 1.0e-5
max_node_updates: 200         # relaxation cap per measurement
relaxation: sweep             # sweep (eq. 19 node by node) | window (one Ceres problem over window_hops edges)
window_hops: 2
loop_closure_hops: 0          # > 0: a new edge closing a loop longer than this escalates (0 = off)
loop_closure_action: loop_window  # loop_window (the loop's nodes + 2 hops) | batch (eqs 10 + 18)
loop_max_iterations: 50
leg_length_terms: false       # the extension's |x_j - x_i|^2 term per pose relation (relaxation and batch); false: the paper's eq. 10
max_iterations: 200           # batch optimisation (optimize service)
node_marker_size_m: 0.03
snapshot_pixels: 72           # the camera's pixel count (robot.yaml camera.pixels); add_node refuses other lengths
journal: ""                   # append-only journal of every accepted operation ("" = none; launch files set one)
autoload: true                # on start, replay the journal (a respawned mapper comes back with its graph)
