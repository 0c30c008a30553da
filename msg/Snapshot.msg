# A panoramic horizon snapshot: a circular 1-D grey image.
# header.frame_id is the camera's body frame (base_link); header.stamp the time it was taken.
# intensities[n] is the grey level (0..255, not quantised) seen at bearing n * 360/N degrees,
# counter-clockwise from the robot's forward axis (REP-103), averaged over the pixel's sub-rays.
std_msgs/Header header
float32[] intensities
