#!/usr/bin/python3
"""rostest checker for the explorer through the nodes (launch/exploration.launch without its client):
the explore action's feedback arrives and its node count grows; cancelling pauses (the node count
stays, the robot stops); a new goal resumes and reaches the node budget; the final graph is connected;
node positions, after a rigid alignment, lie within position_tolerance_m of the truth (the true pose
of each node is the ground truth when it appears on the latched view_graph, the robot at rest);
save_graph then load_graph gives the same graph back. With kill_mapper, graph_mapper is killed with
SIGKILL twice: while paused (the respawned mapper must export byte for byte the graph saved just before
the kill) and while exploring (the run must still reach its node budget)."""
import math
import os
import signal
import threading
import time
import unittest
import xmlrpc.client

import actionlib
import rosgraph
import rosnode
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from nav_msgs.msg import Odometry
from view_graph_nav.msg import ExploreAction, ExploreGoal, ViewGraph
from view_graph_nav.srv import GetGraph, GraphFile

PKG = "view_graph_nav"


def rigid_alignment_errors(estimate, truth):
    """Per-point distances after the least-squares rigid 2-D alignment of estimate onto truth."""
    n = len(estimate)
    ex = sum(p[0] for p in estimate) / n
    ey = sum(p[1] for p in estimate) / n
    tx = sum(p[0] for p in truth) / n
    ty = sum(p[1] for p in truth) / n
    a = b = 0.0
    for (px, py), (qx, qy) in zip(estimate, truth):
        px, py, qx, qy = px - ex, py - ey, qx - tx, qy - ty
        a += px * qx + py * qy
        b += px * qy - py * qx
    angle = math.atan2(b, a)
    c, s = math.cos(angle), math.sin(angle)
    errors = []
    for (px, py), (qx, qy) in zip(estimate, truth):
        px, py = px - ex, py - ey
        errors.append(math.hypot(c * px - s * py + tx - qx, s * px + c * py + ty - qy))
    return errors


def connected(graph):
    if not graph.nodes:
        return True
    adjacent = {n.id: set() for n in graph.nodes}
    for e in graph.edges:
        adjacent[e.a].add(e.b)
        adjacent[e.b].add(e.a)
    seen, stack = {graph.nodes[0].id}, [graph.nodes[0].id]
    while stack:
        for m in adjacent[stack.pop()]:
            if m not in seen:
                seen.add(m)
                stack.append(m)
    return len(seen) == len(graph.nodes)


def graph_key(graph):
    nodes = [(n.id, round(n.pose.x, 9), round(n.pose.y, 9), round(n.pose.theta, 9), len(n.snapshot),
              tuple(round(b, 9) for b in n.dead_end_bearings)) for n in graph.nodes]
    return nodes, [(e.a, e.b, e.kind, e.measurements) for e in graph.edges]


class ExplorationTest(unittest.TestCase):
    def setUp(self):
        rospy.init_node("exploration_checker")
        self.max_nodes = rospy.get_param("~max_nodes", 15)
        self.pause_after_nodes = rospy.get_param("~pause_after_nodes", 5)
        self.tolerance_m = rospy.get_param("~position_tolerance_m", 0.10)
        self.sim_limit_s = rospy.get_param("~sim_time_limit_s", 2000.0)
        self.graph_file = rospy.get_param("~graph_file", "/tmp/vgn_exploration_test/graph.yaml")
        self.kill_mapper = rospy.get_param("~kill_mapper", False)
        self.mapper_name = rospy.get_param("~mapper_name", "/graph_mapper")
        self.lock = threading.Lock()
        self.truth = None
        self.node_truth = []
        self.feedback = []
        rospy.Subscriber("base_pose_ground_truth", Odometry, self.on_truth, queue_size=50)
        rospy.Subscriber("view_graph", ViewGraph, self.on_graph, queue_size=5)
        self.client = actionlib.SimpleActionClient("explore", ExploreAction)
        self.assertTrue(self.client.wait_for_server(rospy.Duration(120.0)), "no explore action server")
        rospy.wait_for_service("get_graph", timeout=60.0)
        self.get_graph = rospy.ServiceProxy("get_graph", GetGraph)
        self.save_graph = rospy.ServiceProxy("save_graph", GraphFile)
        self.load_graph = rospy.ServiceProxy("load_graph", GraphFile)

    def on_truth(self, msg):
        q = msg.pose.pose.orientation
        with self.lock:
            self.truth = (msg.pose.pose.position.x, msg.pose.pose.position.y,
                          math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z)))

    def on_graph(self, msg):
        with self.lock:
            if self.truth is None:
                return
            while len(self.node_truth) < len(msg.nodes):
                self.node_truth.append(self.truth)

    def on_feedback(self, feedback):
        with self.lock:
            self.feedback.append(feedback)

    def latest_truth(self):
        with self.lock:
            return self.truth

    def wait_sim(self, condition, what):
        deadline = rospy.Time.now() + rospy.Duration(self.sim_limit_s)
        while not rospy.is_shutdown() and not condition():
            self.assertLess(rospy.Time.now(), deadline, "sim time limit waiting for " + what)
            rospy.sleep(0.05)

    def mapper_pid(self):
        try:
            uri = rosnode.get_api_uri(rosgraph.Master(rospy.get_name()), self.mapper_name, skip_cache=True)
            return xmlrpc.client.ServerProxy(uri).getPid(rospy.get_name())[2] if uri else None
        except Exception:  # the registration of a dead process, or none yet
            return None

    def kill_and_wait_for_respawn(self):
        """SIGKILL graph_mapper; returns once a new process answers get_graph (wall seconds taken)."""
        pid = self.mapper_pid()
        self.assertIsNotNone(pid, "no pid for " + self.mapper_name)
        start = time.time()
        os.kill(pid, signal.SIGKILL)
        while True:
            self.assertLess(time.time() - start, 60.0, "graph_mapper did not come back within 60 s")
            new_pid = self.mapper_pid()
            if new_pid is not None and new_pid != pid:
                try:
                    self.get_graph()
                    break
                except (rospy.ServiceException, rospy.ROSException):
                    pass
            time.sleep(0.05)
        rospy.loginfo("exploration_checker: graph_mapper pid %d killed with SIGKILL, pid %d answers after %.1f s",
                      pid, new_pid, time.time() - start)
        return time.time() - start

    def check_kill_while_paused(self):
        """The respawned mapper exports the same bytes as the dead one did just before the kill."""
        folder = os.path.dirname(self.graph_file)
        os.makedirs(folder, exist_ok=True)  # save_graph refuses a missing folder (a clean machine has none)
        before_file, after_file = os.path.join(folder, "before_kill.yaml"), os.path.join(folder, "after_kill.yaml")
        saved = self.save_graph(path=before_file)
        self.assertTrue(saved.success, saved.message)
        self.kill_and_wait_for_respawn()
        again = self.save_graph(path=after_file)
        self.assertTrue(again.success, again.message)
        with open(before_file, "rb") as f:
            before = f.read()
        with open(after_file, "rb") as f:
            after = f.read()
        rospy.loginfo("exploration_checker: before the kill '%s', after the respawn '%s': %s", saved.message,
                      again.message, "byte-identical" if before == after else "DIFFERENT")
        self.assertEqual(before, after, "the respawned graph_mapper's export differs from the one before the kill")

    def send(self, max_nodes):
        self.client.send_goal(ExploreGoal(max_nodes=max_nodes, max_time_s=0.0), feedback_cb=self.on_feedback)

    def test_explore_pause_resume_save_load(self):
        # 1. Explore until a few nodes exist; feedback arrives on the way.
        self.send(self.max_nodes)
        self.wait_sim(lambda: self.feedback and self.feedback[-1].nodes >= self.pause_after_nodes,
                      "%d nodes in the feedback" % self.pause_after_nodes)
        # 2. Cancel = pause: the goal ends preempted with reason paused, the robot stops, no node is added.
        self.client.cancel_goal()
        # The state comes with the status topic, the result with its own: wait for both.
        self.wait_sim(lambda: self.client.get_state() not in (GoalStatus.ACTIVE, GoalStatus.PENDING,
                                                              GoalStatus.PREEMPTING)
                      and self.client.get_result() is not None, "the paused result")
        self.assertEqual(self.client.get_state(), GoalStatus.PREEMPTED)
        self.assertEqual(self.client.get_result().end_reason, "paused")
        paused_nodes = len(self.get_graph().graph.nodes)
        rospy.sleep(1.0)  # let the robot come to rest
        before = self.latest_truth()
        rospy.sleep(3.0)
        after = self.latest_truth()
        moved = math.hypot(after[0] - before[0], after[1] - before[1])
        self.assertLess(moved, 0.005, "the robot moved %.3f m while paused" % moved)
        self.assertEqual(len(self.get_graph().graph.nodes), paused_nodes, "nodes were added while paused")
        rospy.loginfo("exploration_checker: paused at %d nodes, robot still (%.4f m in 3 s)", paused_nodes, moved)
        if self.kill_mapper:
            self.check_kill_while_paused()

        # 3. A new goal resumes and reaches the budget.
        self.send(self.max_nodes)
        if self.kill_mapper:  # and once mid-run, while the explorer is calling it
            self.wait_sim(lambda: self.feedback and self.feedback[-1].nodes >= paused_nodes + 3,
                          "%d nodes in the feedback" % (paused_nodes + 3))
            self.kill_and_wait_for_respawn()
        self.wait_sim(lambda: self.client.get_state() not in (GoalStatus.ACTIVE, GoalStatus.PENDING)
                      and self.client.get_result() is not None, "the explore result")
        result = self.client.get_result()
        rospy.loginfo("exploration_checker: result %s: %d nodes, %d edges, %d loop closures", result.end_reason,
                      result.nodes, result.edges, result.loop_closures)
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED, result.end_reason)
        self.assertEqual(result.end_reason, "node_budget")
        self.assertGreater(result.extendable_left, 0, "the budget ended the run, not the frontier")
        graph = self.get_graph().graph
        self.assertGreaterEqual(len(graph.nodes), self.max_nodes)
        self.assertGreater(len(graph.nodes), paused_nodes)

        # Feedback: arrived throughout, node count never shrinking and growing overall.
        counts = [f.nodes for f in self.feedback]
        self.assertGreater(len(counts), 10)
        self.assertEqual(counts, sorted(counts), "feedback node counts went down")
        self.assertGreater(counts[-1], counts[0])
        self.assertTrue(all(f.coverage_estimate_m2 >= 0.0 for f in self.feedback))
        self.assertGreater(self.feedback[-1].coverage_estimate_m2, 0.0)

        # 4. The graph is connected; node positions within the bound of the truth after rigid alignment.
        self.assertTrue(connected(graph), "the final graph is not connected")
        cycles = len(graph.edges) - len(graph.nodes) + 1
        rospy.loginfo("exploration_checker: %d nodes, %d edges (%d independent cycles)", len(graph.nodes),
                      len(graph.edges), cycles)
        with self.lock:
            truth = list(self.node_truth)
        self.assertEqual(len(truth), len(graph.nodes))
        errors = rigid_alignment_errors([(n.pose.x, n.pose.y) for n in graph.nodes], [(t[0], t[1]) for t in truth])
        rmse = math.sqrt(sum(e * e for e in errors) / len(errors))
        rospy.loginfo("exploration_checker: node error after rigid alignment: RMSE %.1f cm, max %.1f cm",
                      100.0 * rmse, 100.0 * max(errors))
        self.assertLess(max(errors), self.tolerance_m)

        # 5. save_graph, then load_graph gives the same graph back.
        os.makedirs(os.path.dirname(self.graph_file), exist_ok=True)
        saved = self.save_graph(self.graph_file)
        self.assertTrue(saved.success, saved.message)
        before = graph_key(self.get_graph().graph)
        loaded = self.load_graph(self.graph_file)
        self.assertTrue(loaded.success, loaded.message)
        self.assertEqual(graph_key(self.get_graph().graph), before)


if __name__ == "__main__":
    rostest.rosrun(PKG, "exploration_integration", ExplorationTest)
