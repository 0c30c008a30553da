#include "view_graph_nav/graph/graph_mapper.h"

#include <cmath>
#include <filesystem>
#include <limits>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/graph/solve_outcome.h"
#include "view_graph_nav/graph/synthetic_graph.h"
#include "view_graph_nav/graph/view_graph_io.h"

namespace vgn {
namespace {

Snapshot stripes(int phase) {
  Snapshot s;
  for (int i = 0; i < 72; ++i) s.values.push_back(128.0 + 80.0 * std::sin(0.35 * (i + phase)) + 6.0 * (i % 7));  // grey levels
  return s;
}

TEST(GraphMapper, NewNodesArePlacedThroughMapFromOdomAndBecomeTheReference) {
  GraphMapper mapper;
  EXPECT_EQ(mapper.reference(), -1);
  const Pose2 identity = mapper.mapFromOdom();
  EXPECT_EQ(identity.x, 0.0);
  const NodeId a = mapper.addNode(stripes(0), {0.0, 0.0, 0.0}, Eigen::Matrix3d::Zero());
  const NodeId b = mapper.addNode(stripes(5), {0.3, 0.1, 0.5}, 1e-4 * Eigen::Matrix3d::Identity());
  EXPECT_EQ(a, 0);
  EXPECT_EQ(b, 1);
  EXPECT_EQ(mapper.reference(), 1);
  EXPECT_NEAR(mapper.graph().node(1).pose.x, 0.3, 1e-12);
  // Move node 1 in the map (as relaxation would): map → odom becomes P_1 ⊕ O_1⁻¹, and the next node is
  // placed through it.
  ViewGraph moved = mapper.graph();
  const Pose2 p1{0.35, 0.05, 0.45};
  moved.setPose(1, p1);
  GraphMapper corrected;
  corrected.addNode(stripes(0), {0, 0, 0}, Eigen::Matrix3d::Zero());
  corrected.addNode(stripes(5), {0.3, 0.1, 0.5}, Eigen::Matrix3d::Zero());
  const std::string path = (std::filesystem::temp_directory_path() / "vgn_mapper_moved.yaml").string();
  saveViewGraph(moved, path);
  corrected.load(path);
  std::filesystem::remove(path);
  const Pose2 mfo = corrected.mapFromOdom();
  const Pose2 expected = compose(p1, inverse(Pose2{0.3, 0.1, 0.5}));
  EXPECT_NEAR(mfo.x, expected.x, 1e-12);
  EXPECT_NEAR(mfo.y, expected.y, 1e-12);
  EXPECT_NEAR(mfo.theta, expected.theta, 1e-12);
  const NodeId c = corrected.addNode(stripes(9), {0.6, 0.2, 0.5}, Eigen::Matrix3d::Zero());
  const Pose2 placed = corrected.graph().node(c).pose;
  const Pose2 want = compose(mfo, {0.6, 0.2, 0.5});
  EXPECT_NEAR(placed.x, want.x, 1e-12);
  EXPECT_NEAR(placed.y, want.y, 1e-12);
}

TEST(GraphMapper, RefusedInputsLeaveTheGraphExactlyAsItWas) {
  GraphMapper mapper;
  mapper.addNode(stripes(0), {0, 0, 0}, Eigen::Matrix3d::Zero());
  mapper.addNode(stripes(3), {0.3, 0, 0}, Eigen::Matrix3d::Zero());
  const ViewGraph before = mapper.graph();
  TripletMeasurement bad;
  bad.i = 0;
  bad.j = 1;
  bad.k = 7;  // unknown node
  EXPECT_THROW(mapper.addTriplet(bad), InvalidArgument);
  bad.k = 0;
  bad.x_j = {std::nan(""), 0.0};
  EXPECT_THROW(mapper.addTriplet(bad), InvalidArgument);
  bad.x_j = {0.3, 0.0};
  bad.covariance(0, 1) = 0.5;  // not symmetric
  EXPECT_THROW(mapper.addTriplet(bad), InvalidArgument);
  PoseRelation self;
  self.from = self.to = 1;
  EXPECT_THROW(mapper.addPoseRelation(self), InvalidArgument);
  HeadingMeasurement h;
  h.from = 0;
  h.to = 1;
  h.variance_rad2 = -1.0;
  EXPECT_THROW(mapper.addHeading(h), InvalidArgument);
  EXPECT_THROW(mapper.markEdge(0, 0, EdgeKind::kNonTraversable), InvalidArgument);
  EXPECT_THROW(mapper.optimize("simulated-annealing"), InvalidArgument);
  EXPECT_THROW(mapper.addNode(Snapshot{std::vector<double>(36, 1.0)}, {0, 0, 0}, Eigen::Matrix3d::Zero()),
               InvalidArgument);  // wrong pixel count (and zero variance)
  EXPECT_THROW(mapper.load("/nonexistent/graph.yaml"), IoError);
  EXPECT_TRUE(mapper.graph() == before);
}

TEST(GraphMapper, AnchoringsCountEveryReAnchoringOfMapFromOdomAndNoRefusedOne) {
  GraphMapper mapper;
  EXPECT_EQ(mapper.anchorings(), 0);
  mapper.addNode(stripes(0), {0, 0, 0}, Eigen::Matrix3d::Zero());
  mapper.addNode(stripes(3), {0.3, 0, 0}, Eigen::Matrix3d::Zero());
  EXPECT_EQ(mapper.anchorings(), 2);  // each recorded node
  mapper.recalibrate(0, {0.01, 0.0, 0.1}, 0.05);
  EXPECT_EQ(mapper.anchorings(), 3);
  EXPECT_THROW(mapper.recalibrate(7, {0, 0, 0}, 0.0), InvalidArgument);
  EXPECT_THROW(mapper.recalibrate(0, {std::nan(""), 0, 0}, 0.0), InvalidArgument);
  EXPECT_EQ(mapper.anchorings(), 3);
  mapper.setGraph(mapper.graph());
  EXPECT_EQ(mapper.anchorings(), 4);
  // Measurements move nodes but do not re-anchor.
  PoseRelation r;
  r.from = 0;
  r.to = 1;
  r.delta = {0.31, 0.0, 0.0};
  r.covariance = 1e-4 * Eigen::Matrix3d::Identity();
  mapper.addPoseRelation(r);
  EXPECT_EQ(mapper.anchorings(), 4);
}

TEST(GraphMapper, MeasurementsRelaxTowardsTheTruth) {
  GridGraphOptions options;
  options.rows = 3;
  options.cols = 3;
  options.noise = false;
  const SyntheticViewGraph synthetic = makeGridViewGraph(options);
  GraphMapper mapper;
  // Nodes at perturbed positions (odometry), then every measurement through the mapper.
  for (std::size_t n = 0; n < synthetic.truth.size(); ++n) {
    Pose2 odom = synthetic.truth[n];
    if (n >= 2) {
      odom.x += 0.05 * std::cos(1.0 + n);
      odom.y += 0.05 * std::sin(2.0 + n);
    }
    mapper.addNode(stripes(static_cast<int>(n)), odom, Eigen::Matrix3d::Zero());
  }
  int updates = 0;
  for (const auto& t : synthetic.triplets) updates += mapper.addTriplet(t).node_updates;
  for (const auto& h : synthetic.headings) mapper.addHeading(h);
  EXPECT_GT(updates, 0);
  mapper.optimize("triplet-batch");
  for (std::size_t n = 0; n < synthetic.truth.size(); ++n) {
    EXPECT_NEAR(mapper.graph().node(static_cast<NodeId>(n)).pose.x, synthetic.truth[n].x, 1e-5) << n;
    EXPECT_NEAR(mapper.graph().node(static_cast<NodeId>(n)).pose.y, synthetic.truth[n].y, 1e-5) << n;
  }
  EXPECT_GT(mapper.measurementsOn(0, 1), 0);
}

TEST(GraphMapper, AClosingRelationEscalatesOnceAndARepeatedOneNot) {
  // Eight nodes on a circle joined in order; the relation 7 → 0 adds an edge whose ends were 7 edges
  // apart: a loop closure with loop_closure_hops = 4. A second measurement on that edge adds no edge.
  GraphMapperOptions options;
  options.relaxation.method = RelaxationMethod::kWindow;
  options.relaxation.loop_closure_hops = 4;
  GraphMapper mapper(options);
  std::vector<Pose2> truth;
  for (int n = 0; n < 8; ++n) {
    const double a = 0.25 * kPi * n;
    truth.push_back({std::cos(a), std::sin(a), wrapAngle(a + 0.5 * kPi)});
    mapper.addNode(stripes(n), truth.back(), Eigen::Matrix3d::Zero());
  }
  auto relation = [&](int from, int to) {
    PoseRelation r;
    r.from = from;
    r.to = to;
    r.delta = between(truth[static_cast<std::size_t>(from)], truth[static_cast<std::size_t>(to)]);
    r.covariance = 1e-4 * Eigen::Matrix3d::Identity();
    return r;
  };
  for (int n = 1; n < 8; ++n) EXPECT_EQ(mapper.addPoseRelation(relation(n - 1, n)).escalations, 0) << n;
  EXPECT_EQ(mapper.addPoseRelation(relation(7, 0)).escalations, 1);
  EXPECT_EQ(mapper.addPoseRelation(relation(7, 0)).escalations, 0);
}

TEST(GraphMapper, LocalizeRanksNodesInTheRegionBySimilarity) {
  GraphMapper mapper;
  mapper.addNode(stripes(0), {0.0, 0.0, 0.0}, Eigen::Matrix3d::Zero());
  mapper.addNode(stripes(20), {0.2, 0.0, 0.0}, Eigen::Matrix3d::Zero());
  mapper.addNode(stripes(0), {3.0, 0.0, 0.0}, Eigen::Matrix3d::Zero());  // same view, far away
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.01, 0.01, 0.1).asDiagonal();  // σ = 10 cm
  const auto ranked = mapper.localize(stripes(1), {0.1, 0.0, 0.0}, cov, 5.99, 0.0);
  ASSERT_EQ(ranked.size(), 2u);  // node 2 is outside the region
  EXPECT_EQ(ranked[0].node, 0);
  EXPECT_GT(ranked[0].similarity, ranked[1].similarity);
  // A radius alone also works; a zero region finds nothing.
  EXPECT_EQ(mapper.localize(stripes(1), {3.0, 0.0, 0.0}, cov, 0.0, 0.05).size(), 1u);
  EXPECT_TRUE(mapper.localize(stripes(1), {9.0, 9.0, 0.0}, cov, 0.0, 0.0).empty());
  EXPECT_THROW(mapper.localize(stripes(1), {0, 0, 0}, Eigen::Matrix3d::Zero(), 5.99, 0.0), InvalidArgument);
}

TEST(SolveOutcome, OnlyAUsableSolveWithAFiniteCostCounts) {
  SolveReport ok;
  ok.usable = true;
  ok.initial_cost = 3.0;
  ok.final_cost = 1.0;
  EXPECT_EQ(solveFailureReason(ok), "");
  EXPECT_NO_THROW(requireSolveUsable(ok, "x"));
  SolveReport failed = ok;
  failed.usable = false;
  failed.message = "se2: Termination: FAILURE";
  EXPECT_NE(solveFailureReason(failed), "");
  try {
    requireSolveUsable(failed, "optimize se2");
    ADD_FAILURE() << "a failed solve passed";
  } catch (const SolveFailed& e) {
    EXPECT_NE(std::string(e.what()).find("Termination: FAILURE"), std::string::npos) << e.what();
  }
  for (double cost : {-1.0, std::numeric_limits<double>::infinity(), std::nan("")}) {
    SolveReport bad = ok;
    bad.final_cost = cost;  // Ceres reports -1 when it did not start
    EXPECT_THROW(requireSolveUsable(bad, "x"), SolveFailed) << cost;
  }
}

TEST(GraphMapper, SnapshotsOfAnotherLengthThanConfiguredAreRefused) {
  GraphMapperOptions options;
  options.snapshot_pixels = 72;
  GraphMapper mapper(options);
  Snapshot short_view = stripes(0);
  short_view.values.resize(71);
  EXPECT_THROW(mapper.addNode(short_view, {0, 0, 0}, Eigen::Matrix3d::Zero()), InvalidArgument);
  EXPECT_THROW(mapper.addNode(Snapshot{}, {0, 0, 0}, Eigen::Matrix3d::Zero()), InvalidArgument);
  EXPECT_EQ(mapper.graph().nodeCount(), 0);
  EXPECT_EQ(mapper.addNode(stripes(0), {0, 0, 0}, Eigen::Matrix3d::Zero()), 0);
}

}  // namespace
}  // namespace vgn
