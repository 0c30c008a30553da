#!/usr/bin/python3
"""Publishes one static transform on /tf_static (tf2_ros's static_transform_publisher is not packaged
in Debian). Usage: static_frame.py x y yaw parent child   (metres, radians)."""
import math
import sys

import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped


def main():
    argv = rospy.myargv(sys.argv)
    if len(argv) != 6:
        sys.stderr.write("usage: static_frame.py x y yaw parent_frame child_frame\n")
        return 2
    try:
        x, y, yaw = (float(v) for v in argv[1:4])
    except ValueError:
        sys.stderr.write("static_frame.py: x, y and yaw must be numbers, got %s\n" % " ".join(argv[1:4]))
        return 2
    rospy.init_node("static_frame", anonymous=True)
    t = TransformStamped()
    t.header.stamp = rospy.Time(0)
    t.header.frame_id = argv[4]
    t.child_frame_id = argv[5]
    t.transform.translation.x = x
    t.transform.translation.y = y
    t.transform.rotation.z = math.sin(yaw / 2.0)
    t.transform.rotation.w = math.cos(yaw / 2.0)
    broadcaster = tf2_ros.StaticTransformBroadcaster()
    broadcaster.sendTransform(t)
    rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
