# IR proximity readings, one per sensor, 10-bit (0 = nothing within range, 1023 = contact).
# The order and placement of the sensors are those of the robot description (config/robot.yaml,
# ir.sensors); header.frame_id is base_link. Larger means nearer; brighter surfaces answer earlier.
std_msgs/Header header
uint16[] values
