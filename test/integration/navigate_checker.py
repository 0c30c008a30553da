#!/usr/bin/python3
"""rostest checker for the explorer's navigate action (launch/navigate.launch): saves a graph of the
small arena with `vgn explore` (and its nodes_truth.tum), loads it into graph_mapper with load_graph,
then navigates from node 0 (where the robot starts) to two interior targets and checks that the robot's true
position ends within arrival_tolerance_m of each target node's true recording position; a goal off the
mapped area and a node in no cluster within the shortcut distance (a node id beyond the graph stands in
for it when every node is reachable) end with their reasons, and the node keeps serving goals."""
import math
import os
import subprocess
import threading
import unittest

import actionlib
import roslib.packages
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from nav_msgs.msg import Odometry
from view_graph_nav.msg import NavigateAction, NavigateGoal
from view_graph_nav.srv import GraphFile

PKG = "view_graph_nav"


def read_tum(path):
    poses = []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            v = [float(x) for x in line.split()]
            poses.append((v[1], v[2]))
    return poses


class NavigateTest(unittest.TestCase):
    def setUp(self):
        self.tolerance = rospy.get_param("~arrival_tolerance_m", 0.10)
        self.out = rospy.get_param("~graph_dir", "/tmp/vgn_navigate_test")
        self.arena = rospy.get_param("~arena_file")
        self.lock = threading.Lock()
        self.truth = None
        rospy.Subscriber("base_pose_ground_truth", Odometry, self.on_truth, queue_size=10)
        self.client = actionlib.SimpleActionClient("navigate", NavigateAction)
        self.assertTrue(self.client.wait_for_server(rospy.Duration(60.0)), "no navigate action server")
        rospy.wait_for_service("load_graph", timeout=60.0)
        self.load_graph = rospy.ServiceProxy("load_graph", GraphFile)

    def on_truth(self, msg):
        with self.lock:
            self.truth = (msg.pose.pose.position.x, msg.pose.pose.position.y)

    def navigate(self, goal, timeout_s):
        self.client.send_goal(goal)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(timeout_s)), "navigate goal did not end")
        return self.client.get_state(), self.client.get_result()

    def test_navigate_two_targets_and_refusals(self):
        found = roslib.packages.find_node(PKG, "vgn")
        self.assertTrue(found, "vgn not found in the package's lib folder")
        vgn = found[0]
        subprocess.check_call([vgn, "explore", "--arena", self.arena, "--seed", "1", "--out", self.out],
                              stdout=subprocess.DEVNULL)
        graph = os.path.join(self.out, "graph.yaml")
        nodes = read_tum(os.path.join(self.out, "nodes_truth.tum"))
        loaded = self.load_graph(graph)
        self.assertTrue(loaded.success, loaded.message)
        # Two interior targets (nodes at walls and obstacles are the hardest to home to): the node nearest
        # the arena's centre, then the node nearest (target_x_m, target_y_m).
        def nearest(x, y):
            return min(range(1, len(nodes)), key=lambda i: math.hypot(nodes[i][0] - x, nodes[i][1] - y))
        far = nearest(0.0, 0.0)
        mid = nearest(rospy.get_param("~target_x_m", 0.25), rospy.get_param("~target_y_m", 0.25))
        if mid == far:
            mid = nearest(-0.25, 0.25)
        timeout_s = rospy.get_param("~goal_timeout_s", 1500.0)  # sim time

        # 1. From node 0 (the robot's start) to the node nearest the centre.
        state, result = self.navigate(NavigateGoal(node_id=far, start_node=0), timeout_s)
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.reason)
        self.assertEqual(result.reason, "arrived")
        self.assertEqual(result.target_node, far)
        self.assertEqual(result.visited[0], 0)
        self.assertEqual(result.visited[-1], far)
        rospy.sleep(1.0)
        with self.lock:
            x, y = self.truth
        self.assertLess(math.hypot(x - nodes[far][0], y - nodes[far][1]), self.tolerance)

        # 2. A position off the mapped area ends with its reason.
        off = NavigateGoal(node_id=-1, start_node=-1)
        off.target_pose.header.frame_id = "map"
        off.target_pose.pose.position.x = 5.0
        off.target_pose.pose.position.y = 5.0
        off.target_pose.pose.orientation.w = 1.0
        state, result = self.navigate(off, 300.0)
        self.assertEqual(state, GoalStatus.ABORTED)
        self.assertTrue(result.reason.startswith("off_map"), result.reason)
        state, result = self.navigate(NavigateGoal(node_id=len(nodes) + 5, start_node=-1), 300.0)
        self.assertEqual(state, GoalStatus.ABORTED)
        self.assertTrue(result.reason.startswith("unknown_node"), result.reason)

        # 3. The node keeps serving: on to the second target, from where the last route ended.
        state, result = self.navigate(NavigateGoal(node_id=mid, start_node=-1), timeout_s)
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.reason)
        self.assertEqual(result.visited[0], far)
        rospy.sleep(1.0)
        with self.lock:
            x, y = self.truth
        self.assertLess(math.hypot(x - nodes[mid][0], y - nodes[mid][1]), self.tolerance)


if __name__ == "__main__":
    rospy.init_node("navigate_checker")
    rostest.rosrun(PKG, "navigate_integration", NavigateTest)
