#!/usr/bin/python3
"""rostest checker: seeded fuzzing of graph_mapper's services over ROS (issue 11, "refuse at the door").

A valid graph (a jittered 3 x 3 grid with triplets, headings and pose relations) is fed first. Then, per
service request type (add_node, add_relation with each of its three types, mark_edge, localize,
recalibrate, optimize, save_graph / load_graph), a valid request is mutated in one field at a time with
seeded hostile values (NaN, +-inf, +-1e308, 1e-300, 0, -1, unknown ids, lists cut, emptied or
lengthened, control bytes in paths). Every answer must be either success = false with a printable,
non-empty message and the graph exactly as before, or success = true; the mapper process must stay up,
and the graph must stay solvable: `optimize se2` and `optimize triplet-batch` succeed after every batch
of mutations. Mutations that rospy cannot serialise (a fixed-size array of the wrong length) never
leave the client: they are counted apart, not sent."""
import copy
import math
import os
import random
import tempfile
import unittest

import genpy
import rospy
import rostest
from geometry_msgs.msg import Pose2D
from view_graph_nav.msg import HeadingMeasurement, PoseRelation, Snapshot, TripletMeasurement
from view_graph_nav.srv import (AddNode, AddNodeRequest, AddRelation, AddRelationRequest, GetGraph, GraphFile,
                                GraphFileRequest, Localize, LocalizeRequest, MarkEdge, MarkEdgeRequest, Optimize,
                                OptimizeRequest, Recalibrate, RecalibrateRequest)

PKG = "view_graph_nav"
HOSTILE_FLOATS = [float("nan"), float("inf"), -float("inf"), 1e308, -1e308, 1e-300, -1e-300, 0.0, -1.0, 1e30,
                  -1e30, 3.0e9]
HOSTILE_INTS = [-1, -2147483648, 2147483647, 9, 1000000, 0]
HOSTILE_STRINGS = ["", "\x01\x02", "se3", "triplet-batch\n", "/nonexistent/dir/graph.yaml", "a" * 5000,
                   "/proc/self/mem", "\x7f\x1b[31m"]


def grid(rows=3, cols=3, seed=11):
    rng = random.Random(seed)
    poses = [(0.3 * c + rng.uniform(-0.05, 0.05), 0.3 * r + rng.uniform(-0.05, 0.05), rng.uniform(-math.pi, math.pi))
             for r in range(rows) for c in range(cols)]
    edges = [(r * cols + c, r * cols + c + 1) for r in range(rows) for c in range(cols - 1)]
    edges += [(r * cols + c, (r + 1) * cols + c) for r in range(rows - 1) for c in range(cols)]
    return poses, edges


def in_frame(frame, point):
    c, s = math.cos(frame[2]), math.sin(frame[2])
    dx, dy = point[0] - frame[0], point[1] - frame[1]
    return (c * dx + s * dy, -s * dx + c * dy)


def relative(a, b):
    x, y = in_frame(a, b)
    return (x, y, math.atan2(math.sin(b[2] - a[2]), math.cos(b[2] - a[2])))


def snapshot(seed):
    rng = random.Random(seed)
    return Snapshot(intensities=[128.0 + 60.0 * math.sin(0.2 * i + seed) + rng.uniform(-20, 20) for i in range(72)])


def graph_key(graph):
    nodes = [(n.id, n.pose.x, n.pose.y, n.pose.theta, tuple(n.snapshot), tuple(n.dead_end_bearings))
             for n in graph.nodes]
    edges = [(e.a, e.b, e.kind, e.measurements) for e in graph.edges]
    return nodes, edges


def printable(text):
    return all(ch in "\t" or 32 <= ord(ch) != 127 for ch in text)


def numeric_fields(msg, prefix=""):
    """(path, kind) of every number, number list and string in a message, depth first."""
    out = []
    for name, slot_type in zip(msg.__slots__, msg._slot_types):
        value = getattr(msg, name)
        path = prefix + name
        if hasattr(value, "__slots__"):
            out += numeric_fields(value, path + ".")
        elif slot_type.startswith(("float", "int", "uint")) and "[" in slot_type:
            out.append((path, "list"))
        elif slot_type.startswith(("float", "int", "uint")):
            out.append((path, "float" if slot_type.startswith("float") else "int"))
        elif slot_type == "string":
            out.append((path, "string"))
    return out


def get_path(msg, path):
    for part in path.split("."):
        msg = getattr(msg, part)
    return msg


def set_path(msg, path, value):
    parts = path.split(".")
    for part in parts[:-1]:
        msg = getattr(msg, part)
    setattr(msg, parts[-1], value)


def read_by_server(request, path):
    """Whether the server reads this field for this request (add_relation reads only the member its type
    names, mark_edge's bearing only for a dead end; headers are not read)."""
    if ".header." in path or path.startswith("header."):
        return False
    if isinstance(request, AddRelationRequest):
        active = {AddRelationRequest.POSE_RELATION: "pose_relation.", AddRelationRequest.TRIPLET: "triplet.",
                  AddRelationRequest.HEADING: "heading."}[request.type]
        return path == "type" or path.startswith(active)
    if isinstance(request, MarkEdgeRequest):
        return path != "bearing_rad" or request.kind == MarkEdgeRequest.DEAD_END
    return True


def mutate(rng, request, folder):
    """A copy of `request` with one field replaced by a hostile value; returns (copy, description). A
    relative path is put under `folder`, so accepted saves do not litter the mapper's working folder."""
    mutated = copy.deepcopy(request)
    path, kind = rng.choice([f for f in numeric_fields(mutated) if read_by_server(request, f[0])])
    if kind == "float":
        value = rng.choice(HOSTILE_FLOATS)
    elif kind == "int":
        value = rng.choice(HOSTILE_INTS)
    elif kind == "string":
        value = rng.choice(HOSTILE_STRINGS)
        if path.endswith("path") and value and not value.startswith("/"):
            value = os.path.join(folder, value)
    else:
        values = list(get_path(mutated, path))
        how = rng.randrange(4)
        if how == 0 or not values:
            values = values + [rng.choice(HOSTILE_FLOATS)]
        elif how == 1:
            values = values[:rng.randrange(len(values))]
        elif how == 2:
            values[rng.randrange(len(values))] = rng.choice(HOSTILE_FLOATS)
        else:
            i, j = rng.randrange(len(values)), rng.randrange(len(values))
            values[i], values[j] = values[j] + rng.choice([1e-3, 1.0, 1e6]), values[i]  # asymmetric
        value = values
    set_path(mutated, path, value)
    return mutated, "%s = %r" % (path, value if not isinstance(value, str) else value[:40])


class MapperFuzzTest(unittest.TestCase):
    def setUp(self):
        rospy.init_node("mapper_fuzz_checker", anonymous=True)
        rospy.wait_for_service("add_node", timeout=60.0)
        self.services = {
            "add_node": rospy.ServiceProxy("add_node", AddNode),
            "add_relation": rospy.ServiceProxy("add_relation", AddRelation),
            "mark_edge": rospy.ServiceProxy("mark_edge", MarkEdge),
            "localize": rospy.ServiceProxy("localize", Localize),
            "recalibrate": rospy.ServiceProxy("recalibrate", Recalibrate),
            "optimize": rospy.ServiceProxy("optimize", Optimize),
            "save_graph": rospy.ServiceProxy("save_graph", GraphFile),
            "load_graph": rospy.ServiceProxy("load_graph", GraphFile),
        }
        self.get_graph = rospy.ServiceProxy("get_graph", GetGraph)
        self.poses, self.edges = grid()

    def feed(self):
        cov3 = [1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-3]
        cov4 = [1e-4 if d % 5 == 0 else 0.0 for d in range(16)]
        for n, p in enumerate(self.poses):
            res = self.services["add_node"](AddNodeRequest(snapshot=snapshot(n), odometry_pose=Pose2D(*p),
                                                           odometry_covariance=cov3))
            self.assertTrue(res.success, res.message)
        for a, b in self.edges:
            x = relative(self.poses[a], self.poses[b])
            for req in (AddRelationRequest(type=AddRelationRequest.POSE_RELATION, pose_relation=PoseRelation(
                            from_=a, to=b, delta=Pose2D(*x), covariance=cov3)),
                        AddRelationRequest(type=AddRelationRequest.HEADING, heading=HeadingMeasurement(
                            from_=a, to=b, delta_rad=x[2], variance_rad2=1e-4)),
                        AddRelationRequest(type=AddRelationRequest.TRIPLET, triplet=TripletMeasurement(
                            i=a, j=b, k=a, x_j=x[:2], x_k=(0.0, 0.0), covariance=cov4))):
                res = self.services["add_relation"](req)
                self.assertTrue(res.success, res.message)

    def valid_requests(self, path):
        """One valid request per service request type."""
        cov3 = [1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-3]
        cov4 = [1e-4 if d % 5 == 0 else 0.0 for d in range(16)]
        x01 = relative(self.poses[0], self.poses[1])
        return [
            ("add_node", AddNodeRequest(snapshot=snapshot(99), odometry_pose=Pose2D(0.4, 0.5, 0.2),
                                        odometry_covariance=cov3)),
            ("add_relation", AddRelationRequest(type=AddRelationRequest.POSE_RELATION, pose_relation=PoseRelation(
                from_=0, to=1, delta=Pose2D(*x01), covariance=cov3))),
            ("add_relation", AddRelationRequest(type=AddRelationRequest.TRIPLET, triplet=TripletMeasurement(
                i=1, j=0, k=3, x_j=in_frame(self.poses[1], self.poses[0]), x_k=in_frame(self.poses[1], self.poses[3]),
                covariance=cov4))),
            ("add_relation", AddRelationRequest(type=AddRelationRequest.HEADING, heading=HeadingMeasurement(
                from_=0, to=1, delta_rad=x01[2], variance_rad2=1e-4))),
            ("mark_edge", MarkEdgeRequest(a=0, b=1, kind=MarkEdgeRequest.TRAVERSABLE, bearing_rad=0.0)),
            ("mark_edge", MarkEdgeRequest(a=4, b=0, kind=MarkEdgeRequest.DEAD_END, bearing_rad=1.0)),
            ("localize", LocalizeRequest(snapshot=snapshot(4), pose=Pose2D(0.3, 0.3, 0.0), covariance=cov3,
                                         mahalanobis2=9.0, radius_m=0.3)),
            ("recalibrate", RecalibrateRequest(node_id=4, odometry_pose=Pose2D(0.3, 0.3, 0.1), heading_offset_rad=0.02)),
            ("optimize", OptimizeRequest(method="se2")),
            ("save_graph", GraphFileRequest(path=path)),
            ("load_graph", GraphFileRequest(path=path)),
        ]

    def assert_solvable(self, context):
        for method in ("se2", "triplet-batch"):
            res = self.services["optimize"](OptimizeRequest(method=method))
            self.assertTrue(res.success, "%s after %s: %s" % (method, context, res.message))
            self.assertTrue(math.isfinite(res.final_cost), "%s after %s: cost %r" % (method, context, res.final_cost))

    def test_seeded_mutations_of_every_request_type(self):
        self.feed()
        folder = tempfile.mkdtemp(prefix="vgn_mapper_fuzz_")
        path = os.path.join(folder, "graph.yaml")
        rng = random.Random(int(rospy.get_param("~seed", 3)))
        rounds = int(rospy.get_param("~mutations_per_request", 25))
        counts = {}
        for name, valid in self.valid_requests(path):
            label = name if name != "add_relation" else "add_relation/%d" % valid.type
            tally = counts.setdefault(label, {"refused": 0, "accepted": 0, "unsendable": 0})
            for _ in range(rounds):
                request, what = mutate(rng, valid, folder)
                before = graph_key(self.get_graph().graph)
                try:
                    res = self.services[name](request)
                except (genpy.SerializationError, TypeError, ValueError, OverflowError, AttributeError, IndexError,
                        rospy.ServiceException) as e:
                    # rospy checks fixed array lengths and integer ranges before sending; a
                    # ServiceException would mean the server died or failed to answer.
                    self.assertNotIsInstance(e, rospy.ServiceException, "%s %s: %s" % (label, what, e))
                    tally["unsendable"] += 1
                    continue
                if res.success:
                    tally["accepted"] += 1
                    print("mapper_fuzz: accepted %s %s" % (label, what))
                    continue
                tally["refused"] += 1
                self.assertTrue(res.message, "%s %s refused without a reason" % (label, what))
                self.assertTrue(printable(res.message), "%s %s: raw control byte in %r" % (label, what, res.message))
                self.assertEqual(graph_key(self.get_graph().graph), before,
                                 "%s %s was refused (%s) but changed the graph" % (label, what, res.message))
            self.assert_solvable(label + " mutations")
        for label in sorted(counts):
            c = counts[label]
            print("mapper_fuzz: %-15s refused %2d, accepted %2d, not sendable %2d" % (
                label, c["refused"], c["accepted"], c["unsendable"]))
        # The mutations must reach the server's checks, not only rospy's: every type had refusals.
        for label, c in counts.items():
            self.assertGreater(c["refused"], 0, "%s: no mutation reached a refusal at the server" % label)


if __name__ == "__main__":
    rostest.rosrun(PKG, "mapper_fuzz", MapperFuzzTest)
