# ΔP_ij (eq. 9): the pose of node `to` in the frame of node `from`, with its row-major 3×3 covariance
# (x, y, theta).
int32 from
int32 to
geometry_msgs/Pose2D delta
float64[9] covariance
