# spiral_demo parameters (private namespace). output_dir and arena_file are set by launch/demo.launch.
turn_spacing_m: 0.25         # radial distance between spiral turns
start_radius_m: 0.1
max_radius_m: 1.1            # stays clear of the 300 × 300 cm arena's wall
speed_m_per_s: 0.06
lookahead_m: 0.06
record_spacing_m: 0.2        # a snapshot every 20 cm of path (the paper's 12–30 cm node spacing)
time_limit_s: 1200.0         # sim time
