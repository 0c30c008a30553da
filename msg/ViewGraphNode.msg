# A node of the view graph: its id, the pose estimate in the map frame, the snapshot it is labelled
# with, and the map-frame bearings of dead-end edges (obstacle hits) recorded from it.
int32 id
geometry_msgs/Pose2D pose
float32[] snapshot
float64[] dead_end_bearings
