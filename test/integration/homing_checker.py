#!/usr/bin/python3
"""rostest checker for the homing node (homing.test): move drives the commanded polar vector within the
odometry model's 3 sigma; a malformed goal is rejected at once and the next valid goal succeeds; home
from 30 cm ends within the region of uncertainty; a target from the other side of the arena ends in a
clean failure, not a hang."""
import math
import threading
import unittest

import actionlib
import rospy
import rostest
from geometry_msgs.msg import Pose2D, Twist
from nav_msgs.msg import Odometry
from std_srvs.srv import Trigger
from view_graph_nav.msg import HomeAction, HomeGoal, MoveAction, MoveGoal, Snapshot
from view_graph_nav.srv import SetPose

PKG = "view_graph_nav"


def yaw_of(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


class HomingTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("homing_checker")
        cls.lock = threading.Lock()
        cls.truth = None
        cls.snapshot = None
        rospy.Subscriber("base_pose_ground_truth", Odometry, cls.on_truth, queue_size=10)
        rospy.Subscriber("snapshot", Snapshot, cls.on_snapshot, queue_size=10)
        rospy.wait_for_service("arena_sim/set_pose", timeout=60.0)
        cls.set_pose = rospy.ServiceProxy("arena_sim/set_pose", SetPose)
        cls.reset_odom = rospy.ServiceProxy("odometry/reset", Trigger)
        cls.home = actionlib.SimpleActionClient("home", HomeAction)
        cls.move = actionlib.SimpleActionClient("move", MoveAction)
        assert cls.home.wait_for_server(rospy.Duration(60.0)), "home action server"
        assert cls.move.wait_for_server(rospy.Duration(60.0)), "move action server"

    @classmethod
    def on_truth(cls, msg):
        with cls.lock:
            p = msg.pose.pose
            cls.truth = (p.position.x, p.position.y, yaw_of(p.orientation))

    @classmethod
    def on_snapshot(cls, msg):
        with cls.lock:
            cls.snapshot = msg

    def true_pose(self):
        with self.lock:
            return self.truth

    def teleport(self, x, y, theta):
        res = self.set_pose(Pose2D(x, y, theta))
        self.assertTrue(res.success, res.message)
        rospy.sleep(0.5)  # sim time: let ground truth, odometry and the renderer catch up

    def snapshot_after(self, t):
        deadline = rospy.Time.now() + rospy.Duration(10.0)
        while rospy.Time.now() < deadline:
            with self.lock:
                s = self.snapshot
            if s is not None and s.header.stamp > t:
                return s
            rospy.sleep(0.05)
        self.fail("no snapshot after %.2f" % t.to_sec())

    def test_1_move_drives_the_polar_vector_within_3_sigma(self):
        self.teleport(0.0, 0.0, 0.0)
        start = self.true_pose()
        goal = MoveGoal(turn_rad=math.pi / 2, distance_m=0.15)
        self.move.send_goal(goal)
        self.assertTrue(self.move.wait_for_result(rospy.Duration(120.0)))
        result = self.move.get_result()
        self.assertTrue(result.success, result.message)
        self.assertFalse(result.obstacle)
        rospy.sleep(0.3)
        end = self.true_pose()
        # True displacement in the start frame against the commanded polar vector.
        c, s = math.cos(start[2]), math.sin(start[2])
        dx, dy = end[0] - start[0], end[1] - start[1]
        local = (c * dx + s * dy, -s * dx + c * dy)
        commanded = (0.15 * math.cos(math.pi / 2), 0.15 * math.sin(math.pi / 2))
        cov = result.pose_change_covariance
        sx, sy, st = math.sqrt(cov[0]), math.sqrt(cov[4]), math.sqrt(cov[8])
        # The controller's own tolerances (2 mm, 1 deg) come on top of the odometry error.
        print("move: error x %.4f m (3 sigma %.4f), y %.4f m (3 sigma %.4f), heading %.4f rad (3 sigma %.4f)" % (
            local[0] - commanded[0], 3 * sx, local[1] - commanded[1], 3 * sy, wrap(end[2] - start[2] - math.pi / 2),
            3 * st))
        self.assertLess(abs(local[0] - commanded[0]), 3 * sx + 0.002)
        self.assertLess(abs(local[1] - commanded[1]), 3 * sy + 0.002)
        self.assertLess(abs(wrap(end[2] - start[2] - math.pi / 2)), 3 * st + math.radians(1.0))

    def test_2_malformed_goal_is_rejected_and_the_next_goal_succeeds(self):
        for bad in (Snapshot(intensities=[100.0] * 36), Snapshot(intensities=[float("nan")] * 72),
                    Snapshot(intensities=[50.0] * 72)):
            self.home.send_goal(HomeGoal(node_id=-1, target=bad))
            self.assertTrue(self.home.wait_for_result(rospy.Duration(10.0)))
            result = self.home.get_result()
            self.assertFalse(result.success)
            self.assertEqual(result.reason, "invalid_goal")
            self.assertEqual(self.home.get_state(), actionlib.GoalStatus.ABORTED)
        self.move.send_goal(MoveGoal(turn_rad=float("nan"), distance_m=0.1))
        self.assertTrue(self.move.wait_for_result(rospy.Duration(10.0)))
        self.assertFalse(self.move.get_result().success)
        self.teleport(0.0, 0.0, 0.0)
        self.move.send_goal(MoveGoal(turn_rad=0.0, distance_m=0.05))
        self.assertTrue(self.move.wait_for_result(rospy.Duration(60.0)))
        self.assertTrue(self.move.get_result().success, self.move.get_result().message)

    def test_3_home_from_30_cm_ends_in_the_region_of_uncertainty(self):
        hx, hy = float(rospy.get_param("~home_x")), float(rospy.get_param("~home_y"))
        d = float(rospy.get_param("~start_distance_m"))
        bound = float(rospy.get_param("~uncertainty_radius_m"))
        self.teleport(hx, hy, 0.3)
        target = self.snapshot_after(rospy.Time.now())
        self.teleport(hx + d * math.cos(2.0), hy + d * math.sin(2.0), -1.0)
        self.home.send_goal(HomeGoal(node_id=-1, target=target))
        self.assertTrue(self.home.wait_for_result(rospy.Duration(float(rospy.get_param("~home_timeout_s")))))
        result = self.home.get_result()
        rospy.sleep(0.3)
        end = self.true_pose()
        distance = math.hypot(end[0] - hx, end[1] - hy)
        print("home: success %s (%s), %d iterations, final distance %.3f m, heading offset %.3f rad (true %.3f), "
              "similarity %.3f" % (result.success, result.reason, result.iterations, distance,
                                   result.heading_offset_rad, wrap(end[2] - 0.3), result.similarity))
        self.assertTrue(result.success, result.reason)
        self.assertLess(distance, bound)
        # The last estimate's view matches the target closely (the explorer's weak_success_similarity reads it).
        self.assertGreater(result.similarity, 0.9)
        self.assertLessEqual(result.similarity, 1.0)

    def test_4_far_target_fails_cleanly(self):
        fx, fy = float(rospy.get_param("~far_x")), float(rospy.get_param("~far_y"))
        self.teleport(fx, fy, 0.0)
        target = self.snapshot_after(rospy.Time.now())
        self.teleport(0.0, 0.0, 0.0)
        self.home.send_goal(HomeGoal(node_id=-1, target=target))
        finished = self.home.wait_for_result(rospy.Duration(float(rospy.get_param("~home_timeout_s"))))
        self.assertTrue(finished, "home goal did not end")
        result = self.home.get_result()
        end = self.true_pose()
        print("far home: success %s (%s), %d iterations, final distance to target %.3f m" % (
            result.success, result.reason, result.iterations, math.hypot(end[0] - fx, end[1] - fy)))
        if result.success:  # homing may legitimately reach it; then it must really be there
            self.assertLess(math.hypot(end[0] - fx, end[1] - fy), 0.15)
        else:
            self.assertIn(result.reason, ("too_many_iterations", "repeated_avoidance", "snapshot_timeout"))


if __name__ == "__main__":
    rostest.rosrun(PKG, "homing_integration", HomingTest)
