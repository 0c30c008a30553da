// Two-hop triplets of the pose-graph import (PoseGraphImportOptions::two_hop_triplets_per_edge): which
// triplets are made, their noise-free positions, and their covariance against sampling.
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/graph/pose_graph.h"

namespace vgn {
namespace {

Eigen::Matrix3d information(double sx, double sy, double st, double rho) {
  Eigen::Matrix3d cov;
  cov << sx * sx, rho * sx * sy, 0.3 * sx * st, rho * sx * sy, sy * sy, -0.2 * sy * st, 0.3 * sx * st,
      -0.2 * sy * st, st * st;
  return cov.inverse();
}

// The chain 0 → 1 ← 2 → 3 (edge 1 stored backwards), noise-free measurements.
PoseGraph2D chain() {
  PoseGraph2D g;
  g.poses = {{0, 0, 0}, {1.2, 0.3, 0.4}, {1.9, 1.4, 1.3}, {1.5, 2.6, 2.5}};
  g.edges.push_back({0, 1, between(g.poses[0], g.poses[1]), information(0.05, 0.03, 0.02, 0.3)});
  g.edges.push_back({2, 1, between(g.poses[2], g.poses[1]), information(0.04, 0.06, 0.03, -0.2)});
  g.edges.push_back({2, 3, between(g.poses[2], g.poses[3]), information(0.03, 0.05, 0.025, 0.1)});
  g.had_vertices = true;
  return g;
}

PoseGraphImportOptions twoHopOnly() {
  PoseGraphImportOptions o;
  o.max_triplets_per_node = 0;
  o.go_and_return_triplets = false;
  o.two_hop_triplets_per_edge = 1;
  return o;
}

TEST(TwoHopTriplets, OnAChainTheyBridgeTheMiddleEdgeFromBothEnds) {
  const PoseGraph2D g = chain();
  const ViewGraph vg = viewGraphFromPoseGraph(g, twoHopOnly());
  ASSERT_EQ(vg.triplets().size(), 2u);  // only the middle edge has edges at both ends
  EXPECT_EQ(tripletCountForPoseGraph(g, twoHopOnly()), 2);
  // Edge 1 is stored 2 → 1, so its end 2 comes first: (3, 2, 0), then (0, 1, 3) with 3 reached from 1
  // through 2.
  EXPECT_EQ(vg.triplets()[0].i, 3);
  EXPECT_EQ(vg.triplets()[0].j, 2);
  EXPECT_EQ(vg.triplets()[0].k, 0);
  EXPECT_EQ(vg.triplets()[1].i, 0);
  EXPECT_EQ(vg.triplets()[1].j, 1);
  EXPECT_EQ(vg.triplets()[1].k, 3);
  for (const TripletMeasurement& t : vg.triplets()) {  // noise-free: the true positions in i's frame
    const Pose2& xi = g.poses[static_cast<std::size_t>(t.i)];
    EXPECT_LT((t.x_j - between(xi, g.poses[static_cast<std::size_t>(t.j)]).position()).norm(), 1e-12);
    EXPECT_LT((t.x_k - between(xi, g.poses[static_cast<std::size_t>(t.k)]).position()).norm(), 1e-12);
  }
  // Off by default (the paper's triplets); the extension's import has them instead of the go-and-return
  // triplets (one per edge); a negative cap is refused.
  const PoseGraphImportOptions paper;
  EXPECT_EQ(paper.two_hop_triplets_per_edge, 0);
  EXPECT_TRUE(paper.go_and_return_triplets);
  EXPECT_EQ(tripletCountForPoseGraph(g, paper) + 2 - 3, tripletCountForPoseGraph(g, poseGraphImportOptions()));
  EXPECT_EQ(viewGraphFromPoseGraph(g, poseGraphImportOptions()).triplets().size(),
            static_cast<std::size_t>(tripletCountForPoseGraph(g, poseGraphImportOptions())));
  PoseGraphImportOptions bad;
  bad.two_hop_triplets_per_edge = -1;
  EXPECT_THROW(viewGraphFromPoseGraph(g, bad), InvalidArgument);
}

TEST(TwoHopTriplets, TheCapPerEdgeEndTakesTheNearestEdgesInFileOrder) {
  // A star around 1: edges 0-1 (e0), 1-2 (e1), 2-3 (e2), 2-4 (e3). Edge e1's end 1 sees e0 at 1 and
  // e2, e3 at 2; with one per end it takes e2 (|0 − 1| + |2 − 1| = 2 < 3).
  PoseGraph2D g;
  g.poses = {{0, 0, 0}, {1, 0, 0.1}, {2, 0.2, 0.3}, {3, 0.9, 0.2}, {2.4, -1.0, -0.8}};
  for (const auto& [a, b] : std::vector<std::pair<int, int>>{{0, 1}, {1, 2}, {2, 3}, {2, 4}}) {
    g.edges.push_back({a, b, between(g.poses[static_cast<std::size_t>(a)], g.poses[static_cast<std::size_t>(b)]),
                       information(0.05, 0.05, 0.02, 0.0)});
  }
  g.had_vertices = true;
  PoseGraphImportOptions one = twoHopOnly();
  const ViewGraph vg = viewGraphFromPoseGraph(g, one);
  ASSERT_FALSE(vg.triplets().empty());
  EXPECT_EQ(vg.triplets()[0].i, 0);
  EXPECT_EQ(vg.triplets()[0].j, 1);
  EXPECT_EQ(vg.triplets()[0].k, 3);
  PoseGraphImportOptions two = twoHopOnly();
  two.two_hop_triplets_per_edge = 2;
  // e1 at 1: (0,1,3), (0,1,4); e1 at 2: (3,2,0), (4,2,0); e2 at 2: (1,2,...) none past 3; e3 likewise.
  EXPECT_EQ(viewGraphFromPoseGraph(g, two).triplets().size(), 4u);
  EXPECT_EQ(tripletCountForPoseGraph(g, two), 4);
}

TEST(TwoHopTriplets, CovarianceMatchesSampling) {
  const PoseGraph2D g = chain();
  const ViewGraph vg = viewGraphFromPoseGraph(g, twoHopOnly());
  ASSERT_EQ(vg.triplets().size(), 2u);
  const TripletMeasurement& t = vg.triplets()[1];  // (0, 1, 3)
  ASSERT_EQ(t.k, 3);
  std::vector<Eigen::Matrix3d> lower;
  for (const PoseGraphEdge& e : g.edges) lower.push_back(Eigen::Matrix3d(e.information.inverse()).llt().matrixL());
  Random rng(20261215);
  auto noisy = [&](std::size_t e) {  // g2o: X_ij = Z ⊕ δ
    const Eigen::Vector3d unit(rng.gaussian(1), rng.gaussian(1), rng.gaussian(1));
    return compose(g.edges[e].measurement, Pose2::fromVector(lower[e] * unit));
  };
  const int samples = 200000;
  std::vector<Eigen::Vector4d> xs;
  Eigen::Vector4d mean = Eigen::Vector4d::Zero();
  for (int s = 0; s < samples; ++s) {
    const Pose2 a = noisy(0);                                  // 1 in the frame of 0
    const Pose2 b = compose(inverse(noisy(1)), noisy(2));      // 3 in the frame of 1, through 2
    const Eigen::Vector2d x_k = a.position() + rotation(a.theta) * b.position();
    xs.push_back({a.x, a.y, x_k.x(), x_k.y()});
    mean += xs.back();
  }
  mean /= samples;
  Eigen::Matrix4d sampled = Eigen::Matrix4d::Zero();
  for (const auto& x : xs) sampled += (x - mean) * (x - mean).transpose();
  sampled /= samples - 1;
  const double scale = t.covariance.cwiseAbs().maxCoeff();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const double se = std::sqrt((t.covariance(r, r) * t.covariance(c, c) + t.covariance(r, c) * t.covariance(r, c)) /
                                  samples);
      // 5 standard errors plus 3 % of the largest entry for the terms first-order propagation omits.
      EXPECT_NEAR(sampled(r, c), t.covariance(r, c), 5 * se + 0.03 * scale) << "entry " << r << "," << c;
    }
  }
}

}  // namespace
}  // namespace vgn
