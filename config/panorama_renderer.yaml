# panorama_renderer parameters (private namespace). arena_file and robot_file are set by launch/sim.launch.
rate_hz: 10.0                # snapshots per second of sim time
seed: 2                      # image noise
image_rows: 8                # rows of snapshot_image (the snapshot repeated, so rviz shows a band)
frame_id: base_link
