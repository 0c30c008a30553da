# Wheel encoder readings as INCREMENTS since the previous message (never absolute counts or poses).
# Ticks per metre of wheel travel are a property of the robot (config/robot.yaml: ticks_per_m).
# Positive ticks mean the wheel moved the robot forward.
std_msgs/Header header
int32 left_ticks
int32 right_ticks
