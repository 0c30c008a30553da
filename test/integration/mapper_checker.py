#!/usr/bin/python3
"""rostest checker for graph_mapper: a synthetic view graph of known truth fed through add_node and
add_relation (noise-free triplets, go-and-return triplets and headings on a jittered grid) must be
embedded at the truth (up to the gauge, which the first two nodes fix at their true poses); refused
inputs leave get_graph unchanged; map -> odom is published and equals P_n (+) O_n^-1 of the last node;
save_graph, restart the node, load_graph gives the same graph back."""
import math
import os
import random
import subprocess
import tempfile
import time
import unittest

import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import Pose2D
from roslib.packages import find_node
from view_graph_nav.msg import HeadingMeasurement, PoseRelation, Snapshot, TripletMeasurement
from view_graph_nav.srv import AddNode, AddNodeRequest, AddRelation, AddRelationRequest, GetGraph, GraphFile
from view_graph_nav.srv import MarkEdge, MarkEdgeRequest, Optimize, Recalibrate

PKG = "view_graph_nav"
NODE_NAME = "mapper_under_test"


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def compose(a, b):
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], wrap(a[2] + b[2]))


def inverse(a):
    c, s = math.cos(a[2]), math.sin(a[2])
    return (-c * a[0] - s * a[1], s * a[0] - c * a[1], wrap(-a[2]))


def in_frame(frame, point):
    c, s = math.cos(frame[2]), math.sin(frame[2])
    dx, dy = point[0] - frame[0], point[1] - frame[1]
    return (c * dx + s * dy, -s * dx + c * dy)


def snapshot(seed):
    rng = random.Random(seed)
    return Snapshot(intensities=[128.0 + 60.0 * math.sin(0.2 * i + seed) + rng.uniform(-20, 20) for i in range(72)])


def graph_key(graph):
    """Everything a caller sees of a graph, for exact comparison."""
    nodes = [(n.id, round(n.pose.x, 12), round(n.pose.y, 12), round(n.pose.theta, 12), tuple(n.snapshot),
              tuple(n.dead_end_bearings)) for n in graph.nodes]
    edges = [(e.a, e.b, e.kind, e.measurements) for e in graph.edges]
    return nodes, edges


class MapperTest(unittest.TestCase):
    def setUp(self):
        rospy.init_node("mapper_checker", anonymous=True)
        self.binary = find_node(PKG, "graph_mapper")[0]
        self.proc = None
        self.start_mapper()
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)

    def tearDown(self):
        self.stop_mapper()

    def start_mapper(self, args=()):
        self.proc = subprocess.Popen([self.binary, "__name:=" + NODE_NAME] + list(args), stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL)
        rospy.wait_for_service("add_node", timeout=30.0)
        self.add_node = rospy.ServiceProxy("add_node", AddNode)
        self.add_relation = rospy.ServiceProxy("add_relation", AddRelation)
        self.mark_edge = rospy.ServiceProxy("mark_edge", MarkEdge)
        self.get_graph = rospy.ServiceProxy("get_graph", GetGraph)
        self.recalibrate = rospy.ServiceProxy("recalibrate", Recalibrate)
        self.save_graph = rospy.ServiceProxy("save_graph", GraphFile)
        self.load_graph = rospy.ServiceProxy("load_graph", GraphFile)
        self.optimize = rospy.ServiceProxy("optimize", Optimize)

    def stop_mapper(self, kill=False):
        if self.proc is not None:
            if kill:
                self.proc.kill()  # SIGKILL: the master keeps the dead registration until the respawn
            else:
                self.proc.terminate()
            self.proc.wait(timeout=20.0)
            self.proc = None
            # Wait until the service is gone so the restarted node's registration is the one we talk to.
            for _ in range(100):
                try:
                    rospy.wait_for_service("add_node", timeout=0.05)
                    time.sleep(0.05)
                except rospy.ROSException:
                    break

    def truth(self):
        rows = rospy.get_param("~grid_rows", 4)
        cols = rospy.get_param("~grid_cols", 4)
        rng = random.Random(11)
        poses = []
        for r in range(rows):
            for c in range(cols):
                poses.append((0.3 * c + rng.uniform(-0.05, 0.05), 0.3 * r + rng.uniform(-0.05, 0.05),
                              rng.uniform(-math.pi, math.pi)))
        edges = []
        for r in range(rows):
            for c in range(cols):
                n = r * cols + c
                if c + 1 < cols:
                    edges.append((n, n + 1))
                if r + 1 < rows:
                    edges.append((n, n + cols))
        return poses, edges

    def feed(self, poses, edges):
        rng = random.Random(5)
        odometry = []
        for n, p in enumerate(poses):
            # The first two nodes at the truth (they fix the gauge); the others perturbed like odometry.
            o = p if n < 2 else (p[0] + rng.uniform(-0.04, 0.04), p[1] + rng.uniform(-0.04, 0.04),
                                 wrap(p[2] + rng.uniform(-0.1, 0.1)))
            odometry.append(o)
            res = self.add_node(AddNodeRequest(snapshot=snapshot(n), odometry_pose=Pose2D(*o),
                                               odometry_covariance=[1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-3]))
            self.assertTrue(res.success, res.message)
            self.assertEqual(res.id, n)
        neighbours = {n: set() for n in range(len(poses))}
        for a, b in edges:
            neighbours[a].add(b)
            neighbours[b].add(a)
        cov = [0.0] * 16
        for d in range(4):
            cov[5 * d] = 1e-4
        for j in range(len(poses)):
            for i in sorted(neighbours[j]):
                for k in sorted(neighbours[j]):
                    if k < i:
                        continue
                    xj = in_frame(poses[i], poses[j])
                    xk = in_frame(poses[i], poses[k])
                    req = AddRelationRequest(type=AddRelationRequest.TRIPLET,
                                             triplet=TripletMeasurement(i=i, j=j, k=k, x_j=xj, x_k=xk, covariance=cov))
                    res = self.add_relation(req)
                    self.assertTrue(res.success, res.message)
        for a, b in edges:
            req = AddRelationRequest(type=AddRelationRequest.HEADING, heading=HeadingMeasurement(
                from_=a, to=b, delta_rad=wrap(poses[b][2] - poses[a][2]), variance_rad2=1e-4))
            res = self.add_relation(req)
            self.assertTrue(res.success, res.message)
        return odometry

    def test_embedding_refusals_tf_and_restart(self):
        poses, edges = self.truth()
        odometry = self.feed(poses, edges)
        # After the local relaxation alone (eq. 19, run by every add_relation).
        relaxed = self.get_graph().graph
        worst_relaxed = max(math.hypot(relaxed.nodes[n].pose.x - p[0], relaxed.nodes[n].pose.y - p[1])
                            for n, p in enumerate(poses))
        print("mapper: worst position error after relaxation %.3g m" % worst_relaxed)
        self.assertLess(worst_relaxed, float(rospy.get_param("~relaxation_tolerance_m", 0.01)))
        res = self.optimize(method="triplet-batch")
        self.assertTrue(res.success, res.message)
        graph = self.get_graph().graph
        tolerance = float(rospy.get_param("~position_tolerance_m", 1e-4))
        worst = 0.0
        for n, p in enumerate(poses):
            node = graph.nodes[n]
            worst = max(worst, math.hypot(node.pose.x - p[0], node.pose.y - p[1]))
            self.assertLess(abs(wrap(node.pose.theta - p[2])), 1e-3, "heading of node %d" % n)
        print("mapper: worst position error after optimize %.3g m over %d nodes" % (worst, len(poses)))
        self.assertLess(worst, tolerance)

        # Refused inputs: each answers success = false with a reason and leaves the graph unchanged.
        before = graph_key(self.get_graph().graph)
        nan_cov = [float("nan")] + [0.0] * 15
        bad = [
            AddRelationRequest(type=AddRelationRequest.TRIPLET, triplet=TripletMeasurement(
                i=0, j=1, k=99, x_j=(0.3, 0), x_k=(0.6, 0), covariance=[1e-4 if d % 5 == 0 else 0 for d in range(16)])),
            AddRelationRequest(type=AddRelationRequest.TRIPLET, triplet=TripletMeasurement(
                i=0, j=1, k=2, x_j=(float("nan"), 0), x_k=(0.6, 0),
                covariance=[1e-4 if d % 5 == 0 else 0 for d in range(16)])),
            AddRelationRequest(type=AddRelationRequest.TRIPLET, triplet=TripletMeasurement(
                i=0, j=1, k=2, x_j=(0.3, 0), x_k=(0.6, 0), covariance=nan_cov)),
            AddRelationRequest(type=AddRelationRequest.TRIPLET, triplet=TripletMeasurement(
                i=0, j=1, k=2, x_j=(0.3, 0), x_k=(0.6, 0), covariance=[-1.0 if d % 5 == 0 else 0 for d in range(16)])),
            AddRelationRequest(type=AddRelationRequest.HEADING, heading=HeadingMeasurement(
                from_=3, to=3, delta_rad=0.1, variance_rad2=1e-4)),
            AddRelationRequest(type=7),
            # Hostile values of issue 11: a 1e308 delta, a 1e-300 covariance (it would break every later se2).
            AddRelationRequest(type=AddRelationRequest.POSE_RELATION, pose_relation=PoseRelation(
                from_=0, to=1, delta=Pose2D(1e308, 0, 0), covariance=[1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4])),
            AddRelationRequest(type=AddRelationRequest.POSE_RELATION, pose_relation=PoseRelation(
                from_=0, to=1, delta=Pose2D(0.3, 0, 0), covariance=[1e-300, 0, 0, 0, 1e-300, 0, 0, 0, 1e-300])),
            AddRelationRequest(type=AddRelationRequest.HEADING, heading=HeadingMeasurement(
                from_=0, to=1, delta_rad=1e308, variance_rad2=1e-4)),
        ]
        for req in bad:
            res = self.add_relation(req)
            self.assertFalse(res.success)
            self.assertTrue(res.message)
        res = self.mark_edge(MarkEdgeRequest(a=2, b=2, kind=MarkEdgeRequest.NON_TRAVERSABLE))
        self.assertFalse(res.success)
        res = self.add_node(AddNodeRequest(snapshot=Snapshot(intensities=[1.0] * 72), odometry_pose=Pose2D(0, 0, 0)))
        self.assertFalse(res.success)  # zero-variance snapshot
        hostile = snapshot(3)
        hostile.intensities[5] = -1e30
        for req in (AddNodeRequest(snapshot=Snapshot(intensities=[]), odometry_pose=Pose2D(0, 0, 0)),
                    AddNodeRequest(snapshot=hostile, odometry_pose=Pose2D(0, 0, 0)),
                    AddNodeRequest(snapshot=Snapshot(intensities=snapshot(3).intensities[:71]),
                                   odometry_pose=Pose2D(0, 0, 0)),
                    AddNodeRequest(snapshot=snapshot(3), odometry_pose=Pose2D(1e308, 0, 0)),
                    AddNodeRequest(snapshot=snapshot(3), odometry_pose=Pose2D(0, 0, 0),
                                   odometry_covariance=[1e308, 0, 0, 0, 1e308, 0, 0, 0, 1e308])):
            res = self.add_node(req)
            self.assertFalse(res.success, "accepted: %s" % res.message)
            self.assertTrue(res.message)
            print("mapper: refused add_node: %s" % res.message)
        res = self.optimize(method="se2")  # nothing above poisoned the SE(2) baseline
        self.assertTrue(res.success, res.message)
        self.assertEqual(graph_key(self.get_graph().graph), before)

        # map -> odom = P_n (+) O_n^-1 of the last node added (the recalibration reference).
        last = len(poses) - 1
        p_n = (graph.nodes[last].pose.x, graph.nodes[last].pose.y, graph.nodes[last].pose.theta)
        expected = compose(p_n, inverse(odometry[last]))
        # Look up at a time after the last change (the mapper stamps the correction tf_future_s ahead), so
        # the transform cannot be one published before the optimisation.
        rospy.sleep(0.3)
        t = self.tf_buffer.lookup_transform("map", "odom", rospy.Time.now(), rospy.Duration(10.0)).transform
        yaw = 2.0 * math.atan2(t.rotation.z, t.rotation.w)
        print("mapper: map->odom published (%.6f, %.6f, %.6f), expected (%.6f, %.6f, %.6f)" % (
            t.translation.x, t.translation.y, yaw, expected[0], expected[1], expected[2]))
        self.assertAlmostEqual(t.translation.x, expected[0], places=6)
        self.assertAlmostEqual(t.translation.y, expected[1], places=6)
        self.assertAlmostEqual(wrap(yaw - expected[2]), 0.0, places=6)
        m = self.get_graph().map_from_odom  # get_graph answers the same map -> odom, without the tf delay
        self.assertAlmostEqual(m.x, expected[0], places=9)
        self.assertAlmostEqual(m.y, expected[1], places=9)
        self.assertAlmostEqual(wrap(m.theta - expected[2]), 0.0, places=9)

        # recalibrate at an earlier node with a heading offset: map -> odom = (x_n, y_n, phi_n + u) (+) O^-1;
        # an unknown node or a NaN is refused and leaves map -> odom as it was.
        node, odometry_pose, offset = 3, (0.41, -0.12, 0.7), 0.05
        res = self.recalibrate(node_id=node, odometry_pose=Pose2D(*odometry_pose), heading_offset_rad=offset)
        self.assertTrue(res.success, res.message)
        n = graph.nodes[node].pose
        expected = compose((n.x, n.y, n.theta + offset), inverse(odometry_pose))
        m = self.get_graph().map_from_odom
        self.assertAlmostEqual(m.x, expected[0], places=9)
        self.assertAlmostEqual(m.y, expected[1], places=9)
        self.assertAlmostEqual(wrap(m.theta - expected[2]), 0.0, places=9)
        for bad in ({"node_id": len(poses), "heading_offset_rad": 0.0},
                    {"node_id": node, "heading_offset_rad": float("nan")}):
            res = self.recalibrate(odometry_pose=Pose2D(0, 0, 0), **bad)
            self.assertFalse(res.success)
            self.assertTrue(res.message)
        self.assertAlmostEqual(self.get_graph().map_from_odom.x, expected[0], places=9)

        # save_graph, restart the node, load_graph: the same graph comes back.
        path = os.path.join(tempfile.mkdtemp(prefix="vgn_mapper_"), "graph.yaml")
        res = self.save_graph(path=path)
        self.assertTrue(res.success, res.message)
        saved = graph_key(self.get_graph().graph)
        self.stop_mapper()
        self.start_mapper()
        self.assertEqual(len(self.get_graph().graph.nodes), 0)
        res = self.load_graph(path=path + ".missing")
        self.assertFalse(res.success)
        res = self.load_graph(path=path)
        self.assertTrue(res.success, res.message)
        self.assertEqual(graph_key(self.get_graph().graph), saved)


    def test_retry_after_a_lost_answer_is_not_applied_twice(self):
        """The mapper synced a record and died before answering; the client calls again, to it or to its
        respawn: the call is answered as before and not applied a second time."""
        journal = os.path.join(tempfile.mkdtemp(prefix="vgn_mapper_retry_"), "mapper.journal")
        args = ["_journal:=" + journal, "_autoload:=true"]
        self.stop_mapper()
        self.start_mapper(args)
        cov = [1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-3]
        nodes = [AddNodeRequest(snapshot=snapshot(n), odometry_pose=Pose2D(0.3 * n, 0.01 * n, 0.1 * n),
                                odometry_covariance=cov) for n in range(3)]
        for n, req in enumerate(nodes):
            res = self.add_node(req)
            self.assertTrue(res.success, res.message)
            self.assertEqual(res.id, n)
        res = self.add_node(nodes[2])  # the same call again
        self.assertTrue(res.success, res.message)
        self.assertEqual(res.id, 2)
        self.assertIn("retry", res.message)
        self.assertEqual(len(self.get_graph().graph.nodes), 3)
        relation = AddRelationRequest(type=AddRelationRequest.POSE_RELATION, pose_relation=PoseRelation(
            from_=1, to=2, delta=Pose2D(0.3, 0.0, 0.1), covariance=[1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4]))
        res = self.add_relation(relation)
        self.assertTrue(res.success, res.message)
        before = graph_key(self.get_graph().graph)
        # kill -9 after the record was synced (the answer is what was lost), respawn with the journal.
        self.stop_mapper(kill=True)
        self.start_mapper(args)
        deadline = time.time() + 30.0
        while True:  # until the respawned process answers (the dead registration may answer first)
            try:
                graph = self.get_graph().graph
                break
            except rospy.ServiceException:
                self.assertLess(time.time(), deadline, "the respawned mapper did not answer")
                time.sleep(0.1)
        self.assertEqual(graph_key(graph), before)
        res = self.add_relation(relation)
        self.assertTrue(res.success, res.message)
        self.assertIn("retry", res.message)
        self.assertEqual(graph_key(self.get_graph().graph), before, "the retried relation was counted twice")
        relation.pose_relation.delta.x = 0.31  # a new measurement is applied
        res = self.add_relation(relation)
        self.assertTrue(res.success, res.message)
        self.assertNotIn("retry", res.message)
        edge = [e for e in self.get_graph().graph.edges if {e.a, e.b} == {1, 2}][0]
        edge_before = [e for e in before[1] if {e[0], e[1]} == {1, 2}][0]
        self.assertEqual(edge.measurements, edge_before[3] + 1)


if __name__ == "__main__":
    rostest.rosrun(PKG, "mapper_integration", MapperTest)
