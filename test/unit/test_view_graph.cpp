#include "view_graph_nav/graph/view_graph.h"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

Snapshot snapshotOf(int pixels, double start) {
  Snapshot s;
  for (int p = 0; p < pixels; ++p) s.values.push_back(start + p);
  return s;
}

Eigen::Matrix3d cov3() {
  Eigen::Matrix3d c;
  c << 0.04, 0.01, 0.0, 0.01, 0.09, 0.002, 0.0, 0.002, 0.01;
  return c;
}

Eigen::Matrix4d cov4() {
  Eigen::Matrix4d c = Eigen::Matrix4d::Identity() * 0.01;
  c(0, 2) = c(2, 0) = 0.005;  // x_j and x_k correlated
  c(1, 3) = c(3, 1) = 0.004;
  return c;
}

// Four nodes 0..3 with snapshots of 8 pixels, a traversable edge 0–1 and a non-traversable edge 2–3,
// a pose relation, a triplet and a heading.
ViewGraph sampleGraph() {
  ViewGraph g;
  g.addNode(snapshotOf(8, 0), {0, 0, 0});
  g.addNode(snapshotOf(8, 10), {1, 0, 0.5}, {1.1, 0.1, 0.4}, cov3());
  g.addNode(snapshotOf(8, 20), {1, 1, 1.0});
  g.addNode(Snapshot{}, {0, 1, -1.0});
  g.setEdge(0, 1, EdgeKind::kTraversable);
  g.setEdge(3, 2, EdgeKind::kNonTraversable);
  g.addPoseRelation({0, 1, {1, 0, 0.5}, cov3()});
  g.addTriplet({0, 1, 2, {1, 0}, {1, 1}, cov4()});
  g.addHeading({1, 2, 0.5, 1e-3});
  g.addDeadEnd(3, 2.0);
  return g;
}

// Runs `bad` on a copy of `g`, expects InvalidArgument whose message contains every fragment, and
// checks that the copy is exactly as before (strong exception guarantee).
template <typename F>
void expectRejected(const ViewGraph& g, F bad, std::initializer_list<const char*> fragments) {
  ViewGraph copy = g;
  try {
    bad(copy);
    ADD_FAILURE() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string message = e.what();
    for (const char* f : fragments) {
      EXPECT_NE(message.find(f), std::string::npos) << message << " lacks " << f;
    }
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one-line message: " << message;
  }
  EXPECT_TRUE(copy == g) << "the graph changed after a failed call";
}

TEST(ViewGraphTest, NodesGetConsecutiveIdsAndKeepTheirData) {
  ViewGraph g;
  EXPECT_EQ(g.nodeCount(), 0);
  EXPECT_FALSE(g.hasNode(0));
  EXPECT_EQ(g.addNode(snapshotOf(4, 1), {1, 2, 0.3}, {4, 5, -0.2}, cov3()), 0);
  EXPECT_EQ(g.addNode(snapshotOf(4, 7), {3, 4, 0.1}), 1);
  ASSERT_EQ(g.nodeCount(), 2);
  const ViewNode& n = g.node(0);
  EXPECT_EQ(n.id, 0);
  EXPECT_EQ(n.snapshot.values, snapshotOf(4, 1).values);
  EXPECT_EQ(n.pose.x, 1);
  EXPECT_EQ(n.pose.y, 2);
  EXPECT_EQ(n.pose.theta, 0.3);
  EXPECT_EQ(n.odometry_pose.x, 4);
  EXPECT_EQ(n.odometry_pose.theta, -0.2);
  EXPECT_TRUE(n.odometry_covariance == cov3());
  EXPECT_TRUE(g.node(1).odometry_covariance.isZero(0.0));
  EXPECT_TRUE(g.neighbours(0).empty());
  EXPECT_TRUE(g.tripletsOf(1).empty());
  EXPECT_TRUE(g.headingsOf(1).empty());
}

TEST(ViewGraphTest, AnglesAreWrapped) {
  ViewGraph g;
  g.addNode(Snapshot{}, {0, 0, 3 * kPi / 2});
  EXPECT_NEAR(g.node(0).pose.theta, -kPi / 2, 1e-15);
  g.setPose(0, {0, 0, -5 * kPi / 2});
  EXPECT_NEAR(g.node(0).pose.theta, -kPi / 2, 1e-15);
  g.addDeadEnd(0, 2 * kPi + 0.25);
  EXPECT_NEAR(g.node(0).dead_end_bearings_rad.at(0), 0.25, 1e-15);
  // Wrapping is exact on (-π, π]: a value in range is stored bit for bit.
  g.setPose(0, {0, 0, kPi});
  EXPECT_EQ(g.node(0).pose.theta, kPi);
}

TEST(ViewGraphTest, AddNodeValidates) {
  const ViewGraph g = sampleGraph();
  expectRejected(g, [](ViewGraph& c) { c.addNode(Snapshot{}, {kNaN, 0, 0}); }, {"addNode(node 4)", "pose"});
  expectRejected(g, [](ViewGraph& c) { c.addNode(Snapshot{}, {0, 0, kInf}); }, {"addNode", "not finite"});
  expectRejected(g, [](ViewGraph& c) { c.addNode(Snapshot{}, {0, 0, 0}, {0, kNaN, 0}); }, {"odometry pose"});
  Eigen::Matrix3d asymmetric = cov3();
  asymmetric(0, 1) += 1e-3;
  expectRejected(g, [&](ViewGraph& c) { c.addNode(Snapshot{}, {}, {}, asymmetric); },
                 {"odometry covariance", "not symmetric"});
  Eigen::Matrix3d indefinite = Eigen::Matrix3d::Identity();
  indefinite(2, 2) = -0.1;
  expectRejected(g, [&](ViewGraph& c) { c.addNode(Snapshot{}, {}, {}, indefinite); },
                 {"odometry covariance", "semi-definite"});
  Eigen::Matrix3d nan_cov = cov3();
  nan_cov(1, 1) = kNaN;
  expectRejected(g, [&](ViewGraph& c) { c.addNode(Snapshot{}, {}, {}, nan_cov); }, {"non-finite"});
  Snapshot bad_pixel = snapshotOf(8, 0);
  bad_pixel.values[3] = kNaN;
  expectRejected(g, [&](ViewGraph& c) { c.addNode(bad_pixel, {}); }, {"snapshot pixel 3"});
  expectRejected(g, [](ViewGraph& c) { c.addNode(snapshotOf(9, 0), {}); }, {"9 pixels", "node 0"});
}

TEST(ViewGraphTest, OdometryCovarianceMayBeSemiDefinite) {
  ViewGraph g;
  Eigen::Matrix3d rank_one = Eigen::Matrix3d::Zero();
  const Eigen::Vector3d v(1.0, 2.0, 0.5);
  rank_one = v * v.transpose();  // PSD, singular
  EXPECT_EQ(g.addNode(Snapshot{}, {}, {}, rank_one), 0);
  EXPECT_EQ(g.addNode(Snapshot{}, {}, {}, Eigen::Matrix3d::Zero()), 1);
  Eigen::Matrix3d diag = Eigen::Matrix3d::Zero();
  diag(0, 0) = 1e-4;
  EXPECT_EQ(g.addNode(Snapshot{}, {}, {}, diag), 2);
  // Empty snapshots may be mixed with full ones.
  EXPECT_EQ(g.addNode(snapshotOf(5, 0), {}), 3);
  EXPECT_EQ(g.addNode(Snapshot{}, {}), 4);
}

TEST(ViewGraphTest, EdgesAreStoredOrderedAndRelabelled) {
  ViewGraph g;
  for (int n = 0; n < 5; ++n) g.addNode(Snapshot{}, {static_cast<double>(n), 0, 0});
  g.setEdge(3, 1, EdgeKind::kTraversable);
  g.setEdge(1, 0, EdgeKind::kNonTraversable);
  g.setEdge(1, 4, EdgeKind::kTraversable);
  g.setEdge(2, 1, EdgeKind::kTraversable);
  ASSERT_EQ(g.edges().size(), 4u);
  EXPECT_EQ(g.edges()[0].a, 1);
  EXPECT_EQ(g.edges()[0].b, 3);
  EXPECT_EQ(g.edges()[1].a, 0);
  EXPECT_EQ(g.edges()[1].b, 1);
  EXPECT_EQ(g.neighbours(1), (std::vector<NodeId>{0, 2, 3, 4}));
  EXPECT_EQ(g.traversableNeighbours(1), (std::vector<NodeId>{2, 3, 4}));
  EXPECT_EQ(g.neighbours(0), (std::vector<NodeId>{1}));
  EXPECT_TRUE(g.traversableNeighbours(0).empty());
  ASSERT_NE(g.findEdge(3, 1), nullptr);
  EXPECT_EQ(g.findEdge(3, 1), g.findEdge(1, 3));
  EXPECT_EQ(g.findEdge(0, 4), nullptr);
  EXPECT_EQ(g.findEdge(-1, 7), nullptr);

  // Relabel: same edge, new kind, nothing else changes.
  g.setEdge(0, 1, EdgeKind::kTraversable);
  EXPECT_EQ(g.edges().size(), 4u);
  EXPECT_EQ(g.findEdge(0, 1)->kind, EdgeKind::kTraversable);
  EXPECT_EQ(g.traversableNeighbours(0), (std::vector<NodeId>{1}));
  g.setEdge(4, 1, EdgeKind::kNonTraversable);
  EXPECT_EQ(g.edges()[2].kind, EdgeKind::kNonTraversable);
  EXPECT_EQ(g.traversableNeighbours(1), (std::vector<NodeId>{0, 2, 3}));
}

TEST(ViewGraphTest, SetEdgeValidates) {
  const ViewGraph g = sampleGraph();
  expectRejected(g, [](ViewGraph& c) { c.setEdge(0, 4, EdgeKind::kTraversable); },
                 {"setEdge", "unknown node id 4"});
  expectRejected(g, [](ViewGraph& c) { c.setEdge(-1, 0, EdgeKind::kTraversable); }, {"unknown node id -1"});
  expectRejected(g, [](ViewGraph& c) { c.setEdge(2, 2, EdgeKind::kTraversable); }, {"self edge 2-2"});
  expectRejected(g, [](ViewGraph& c) { c.setEdge(0, 1, static_cast<EdgeKind>(7)); }, {"invalid edge kind"});
}

TEST(ViewGraphTest, DeadEndsAndSetPoseValidate) {
  const ViewGraph g = sampleGraph();
  expectRejected(g, [](ViewGraph& c) { c.addDeadEnd(9, 0.0); }, {"addDeadEnd", "unknown node id 9"});
  expectRejected(g, [](ViewGraph& c) { c.addDeadEnd(1, kNaN); }, {"addDeadEnd(node 1)", "not finite"});
  expectRejected(g, [](ViewGraph& c) { c.setPose(4, {}); }, {"setPose", "unknown node id 4"});
  expectRejected(g, [](ViewGraph& c) { c.setPose(2, {0, kNaN, 0}); }, {"setPose(node 2)", "not finite"});
  ViewGraph c = g;
  c.addDeadEnd(1, -0.5);
  c.addDeadEnd(1, 0.5);
  EXPECT_EQ(c.node(1).dead_end_bearings_rad, (std::vector<double>{-0.5, 0.5}));
  c.setPose(2, {5, 6, 0.25});
  EXPECT_EQ(c.node(2).pose.x, 5);
  EXPECT_EQ(c.node(2).pose.theta, 0.25);
}

TEST(ViewGraphTest, PoseRelationsAddTraversableEdgesButDoNotRelabel) {
  ViewGraph g = sampleGraph();
  g.addPoseRelation({2, 1, {0, 1, 0.5}, cov3()});
  ASSERT_NE(g.findEdge(1, 2), nullptr);
  EXPECT_EQ(g.findEdge(1, 2)->kind, EdgeKind::kTraversable);
  const std::size_t edges = g.edges().size();
  g.addPoseRelation({2, 3, {0, 1, 0.5}, cov3()});  // 2–3 is non-traversable
  EXPECT_EQ(g.edges().size(), edges);
  EXPECT_EQ(g.findEdge(2, 3)->kind, EdgeKind::kNonTraversable);
  // Several relations per edge (index m) are kept in order.
  g.addPoseRelation({0, 1, {1.01, 0, 0.49}, cov3()});
  ASSERT_EQ(g.poseRelations().size(), 4u);
  EXPECT_EQ(g.poseRelations()[3].delta.x, 1.01);
  EXPECT_EQ(g.poseRelations()[1].from, 2);
  EXPECT_EQ(g.poseRelations()[1].to, 1);
}

TEST(ViewGraphTest, AddPoseRelationValidates) {
  const ViewGraph g = sampleGraph();
  expectRejected(g, [](ViewGraph& c) { c.addPoseRelation({0, 5, {}, cov3()}); },
                 {"addPoseRelation(0 -> 5)", "unknown node id"});
  expectRejected(g, [](ViewGraph& c) { c.addPoseRelation({1, 1, {}, cov3()}); },
                 {"addPoseRelation(1 -> 1)", "itself"});
  expectRejected(g, [](ViewGraph& c) { c.addPoseRelation({0, 2, {kNaN, 0, 0}, cov3()}); },
                 {"addPoseRelation(0 -> 2)", "delta"});
  Eigen::Matrix3d singular = cov3();
  singular.row(2).setZero();
  singular.col(2).setZero();
  // The relation 0 -> 2 would also add the edge 0–2: the strong guarantee covers that too.
  expectRejected(g, [&](ViewGraph& c) { c.addPoseRelation({0, 2, {}, singular}); },
                 {"addPoseRelation(0 -> 2)", "positive-definite"});
  Eigen::Matrix3d asymmetric = cov3();
  asymmetric(2, 0) = 0.003;
  expectRejected(g, [&](ViewGraph& c) { c.addPoseRelation({0, 2, {}, asymmetric}); }, {"not symmetric"});
  expectRejected(g, [&](ViewGraph& c) { c.addPoseRelation({0, 2, {}, -cov3()}); }, {"positive-definite"});
}

TEST(ViewGraphTest, TripletsAddEdgesAndAreIndexedByNode) {
  ViewGraph g = sampleGraph();  // triplet 0: (0, 1, 2)
  EXPECT_NE(g.findEdge(1, 2), nullptr);
  EXPECT_EQ(g.findEdge(0, 2), nullptr);  // i and k are not consecutive
  g.addTriplet({2, 3, 0, {0, 1}, {1, 1}, cov4()});
  g.addTriplet({1, 0, 1, {-1, 0}, {0, 0}, cov4()});  // go and return
  ASSERT_EQ(g.triplets().size(), 3u);
  EXPECT_NE(g.findEdge(3, 0), nullptr);
  EXPECT_EQ(g.findEdge(2, 3)->kind, EdgeKind::kNonTraversable);  // not relabelled
  EXPECT_EQ(g.tripletsOf(0), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(g.tripletsOf(1), (std::vector<int>{0, 2}));  // once, although it is i and k of triplet 2
  EXPECT_EQ(g.tripletsOf(2), (std::vector<int>{0, 1}));
  EXPECT_EQ(g.tripletsOf(3), (std::vector<int>{1}));
  EXPECT_EQ(g.triplets()[1].x_k, Eigen::Vector2d(1, 1));
  EXPECT_TRUE(g.triplets()[1].covariance == cov4());
}

TEST(ViewGraphTest, AddTripletValidates) {
  const ViewGraph g = sampleGraph();
  expectRejected(g, [](ViewGraph& c) { c.addTriplet({0, 1, 7, {0, 0}, {0, 0}, cov4()}); },
                 {"addTriplet(0, 1, 7)", "unknown node id"});
  expectRejected(g, [](ViewGraph& c) { c.addTriplet({1, 1, 2, {0, 0}, {0, 0}, cov4()}); },
                 {"addTriplet(1, 1, 2)", "distinct"});
  expectRejected(g, [](ViewGraph& c) { c.addTriplet({0, 2, 2, {0, 0}, {0, 0}, cov4()}); }, {"addTriplet(0, 2, 2)"});
  expectRejected(g, [](ViewGraph& c) { c.addTriplet({0, 2, 3, {kNaN, 0}, {0, 0}, cov4()}); }, {"not finite"});
  expectRejected(g, [](ViewGraph& c) { c.addTriplet({0, 2, 3, {0, 0}, {0, kInf}, cov4()}); }, {"not finite"});
  Eigen::Matrix4d singular = cov4();
  singular(3, 3) = singular(1, 3) * singular(1, 3) / singular(1, 1);  // Schur complement 0 → singular
  // Would add the two edges 0–2 and 2–3(exists); neither may remain.
  expectRejected(g, [&](ViewGraph& c) { c.addTriplet({0, 2, 3, {0, 0}, {0, 0}, singular}); },
                 {"addTriplet(0, 2, 3)", "positive-definite"});
  expectRejected(g, [](ViewGraph& c) { c.addTriplet({0, 2, 3, {0, 0}, {0, 0}, Eigen::Matrix4d::Zero()}); },
                 {"positive-definite"});
}

TEST(ViewGraphTest, HeadingsAreValidatedAndIndexed) {
  ViewGraph g = sampleGraph();
  g.addHeading({3, 0, 3 * kPi, 2e-3});
  ASSERT_EQ(g.headings().size(), 2u);
  EXPECT_NEAR(g.headings()[1].delta_rad, kPi, 1e-12);
  EXPECT_EQ(g.headingsOf(0), (std::vector<int>{1}));
  EXPECT_EQ(g.headingsOf(1), (std::vector<int>{0}));
  EXPECT_EQ(g.headingsOf(2), (std::vector<int>{0}));
  EXPECT_EQ(g.findEdge(0, 3), nullptr);  // headings do not add edges
  expectRejected(g, [](ViewGraph& c) { c.addHeading({0, 4, 0, 1}); },
                 {"addHeading(0 -> 4)", "unknown node id"});
  expectRejected(g, [](ViewGraph& c) { c.addHeading({2, 2, 0, 1}); }, {"addHeading(2 -> 2)", "itself"});
  expectRejected(g, [](ViewGraph& c) { c.addHeading({0, 1, kNaN, 1}); }, {"delta_rad"});
  expectRejected(g, [](ViewGraph& c) { c.addHeading({0, 1, 0, 0}); }, {"variance_rad2", "positive"});
  expectRejected(g, [](ViewGraph& c) { c.addHeading({0, 1, 0, -1}); }, {"variance_rad2"});
  expectRejected(g, [](ViewGraph& c) { c.addHeading({0, 1, 0, kInf}); }, {"variance_rad2"});
}

TEST(ViewGraphTest, AccessorsRejectUnknownIds) {
  const ViewGraph g = sampleGraph();
  EXPECT_THROW(g.node(4), InvalidArgument);
  EXPECT_THROW(g.node(-1), InvalidArgument);
  EXPECT_THROW(g.neighbours(4), InvalidArgument);
  EXPECT_THROW(g.traversableNeighbours(-2), InvalidArgument);
  EXPECT_THROW(g.tripletsOf(4), InvalidArgument);
  EXPECT_THROW(g.headingsOf(4), InvalidArgument);
}

TEST(ViewGraphTest, EqualityComparesEverything) {
  const ViewGraph g = sampleGraph();
  EXPECT_TRUE(g == sampleGraph());
  auto differs = [&](auto change) {
    ViewGraph c = sampleGraph();
    change(c);
    return !(c == g);
  };
  EXPECT_TRUE(differs([](ViewGraph& c) { c.setPose(1, {1, 0, 0.5 + 1e-15}); }));
  EXPECT_TRUE(differs([](ViewGraph& c) { c.addDeadEnd(0, 0.0); }));
  EXPECT_TRUE(differs([](ViewGraph& c) { c.setEdge(0, 1, EdgeKind::kNonTraversable); }));
  EXPECT_TRUE(differs([](ViewGraph& c) { c.setEdge(0, 3, EdgeKind::kTraversable); }));
  EXPECT_TRUE(differs([](ViewGraph& c) { c.addPoseRelation({0, 1, {1, 0, 0.5}, cov3()}); }));
  EXPECT_TRUE(differs([](ViewGraph& c) { c.addTriplet({0, 1, 2, {1, 0}, {1, 1}, cov4()}); }));
  EXPECT_TRUE(differs([](ViewGraph& c) { c.addHeading({1, 2, 0.5, 1e-3}); }));
  EXPECT_TRUE(differs([](ViewGraph& c) { c.addNode(Snapshot{}, {}); }));
  // Same content built in another order of edges is a different graph (edge order is part of it).
  ViewGraph a, b;
  for (int n = 0; n < 3; ++n) {
    a.addNode(Snapshot{}, {});
    b.addNode(Snapshot{}, {});
  }
  a.setEdge(0, 1, EdgeKind::kTraversable);
  a.setEdge(1, 2, EdgeKind::kTraversable);
  b.setEdge(1, 2, EdgeKind::kTraversable);
  b.setEdge(0, 1, EdgeKind::kTraversable);
  EXPECT_FALSE(a == b);
  EXPECT_TRUE(ViewGraph() == ViewGraph());
}

TEST(SymmetricPositiveDefiniteTest, AcceptsAndRejectsWithReasons) {
  std::string why;
  EXPECT_TRUE(isSymmetricPositiveDefinite(Eigen::Matrix3d::Identity(), &why));
  EXPECT_TRUE(isSymmetricPositiveDefinite(cov4(), nullptr));
  Eigen::MatrixXd tiny = Eigen::MatrixXd::Identity(2, 2) * 1e-20;  // small but well conditioned
  EXPECT_TRUE(isSymmetricPositiveDefinite(tiny, &why)) << why;
  Eigen::Matrix2d nearly = Eigen::Matrix2d::Identity();
  nearly(0, 1) = 0.5;
  nearly(1, 0) = 0.5 * (1 + 1e-12);  // within the relative tolerance 1e-9
  EXPECT_TRUE(isSymmetricPositiveDefinite(nearly, &why)) << why;

  nearly(1, 0) = 0.5 + 1e-6;
  EXPECT_FALSE(isSymmetricPositiveDefinite(nearly, &why));
  EXPECT_NE(why.find("not symmetric"), std::string::npos);
  Eigen::Matrix2d singular;
  singular << 1, 1, 1, 1;
  EXPECT_FALSE(isSymmetricPositiveDefinite(singular, &why));
  EXPECT_NE(why.find("positive-definite"), std::string::npos);
  Eigen::Matrix2d indefinite;
  indefinite << 1, 2, 2, 1;
  EXPECT_FALSE(isSymmetricPositiveDefinite(indefinite, &why));
  EXPECT_FALSE(isSymmetricPositiveDefinite(Eigen::MatrixXd::Zero(2, 3), &why));
  EXPECT_NE(why.find("square"), std::string::npos);
  EXPECT_FALSE(isSymmetricPositiveDefinite(Eigen::MatrixXd(0, 0), &why));
  Eigen::Matrix2d nan = Eigen::Matrix2d::Identity();
  nan(0, 0) = kNaN;
  EXPECT_FALSE(isSymmetricPositiveDefinite(nan, &why));
  EXPECT_NE(why.find("non-finite"), std::string::npos);
  // Zero diagonal but a large off-diagonal: indefinite although the leading pivot is the issue.
  Eigen::Matrix3d hidden;
  hidden << 4, 0, 0, 0, 0, 1, 0, 1, 0;
  EXPECT_FALSE(isSymmetricPositiveDefinite(hidden, &why));
}

}  // namespace
}  // namespace vgn
