// Synthetic grid view graphs: structure, noise-free consistency, the odometry-like covariance model and
// that the noise is drawn from it.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/embedding_costs.h"
#include "view_graph_nav/graph/synthetic_graph.h"

namespace vgn {
namespace {

TEST(SyntheticGraph, StructureOfAThreeByFourGrid) {
  GridGraphOptions o;
  o.rows = 3;
  o.cols = 4;
  const SyntheticViewGraph s = makeGridViewGraph(o);
  ASSERT_EQ(s.truth.size(), 12u);
  const int edges = 3 * 3 + 2 * 4;  // rows·(cols−1) + (rows−1)·cols
  EXPECT_EQ(static_cast<int>(s.edges.size()), edges);
  EXPECT_EQ(static_cast<int>(s.relations.size()), edges);
  EXPECT_EQ(static_cast<int>(s.headings.size()), edges);
  // Degrees: 4 corners of 2, 6 border nodes of 3, 2 inner nodes of 4 → pairs 4·1 + 6·3 + 2·6 = 34.
  EXPECT_EQ(static_cast<int>(s.triplets.size()), 2 * edges + 34);
  o.both_directions = true;
  EXPECT_EQ(static_cast<int>(makeGridViewGraph(o).triplets.size()), 2 * edges + 68);
  const ViewGraph g = s.makeGraph(s.truth);
  EXPECT_EQ(g.nodeCount(), 12);
  EXPECT_EQ(static_cast<int>(g.edges().size()), edges);
  EXPECT_EQ(g.neighbours(5), (std::vector<NodeId>{1, 4, 6, 9}));
  for (const Pose2& p : s.truth) {
    EXPECT_LE(p.theta, kPi);
    EXPECT_GT(p.theta, -kPi);
  }
}

TEST(SyntheticGraph, NoiseFreeMeasurementsAreConsistentWithTheTruth) {
  GridGraphOptions o;
  o.noise = false;
  const SyntheticViewGraph s = makeGridViewGraph(o);
  const ViewGraph g = s.makeGraph(s.truth);
  EXPECT_LT(positionObjective(g), 1e-18);
  EXPECT_LT(headingObjective(g), 1e-18);
  EXPECT_LT(se2Chi2(g), 1e-18);
  for (const TripletMeasurement& m : s.triplets) {
    if (m.k == m.i) {
      EXPECT_EQ(m.x_k, Eigen::Vector2d::Zero());
    }
  }
}

TEST(SyntheticGraph, SameSeedSameGraphOtherSeedOther) {
  GridGraphOptions o;
  const SyntheticViewGraph a = makeGridViewGraph(o), b = makeGridViewGraph(o);
  o.seed = 2;
  const SyntheticViewGraph c = makeGridViewGraph(o);
  EXPECT_EQ(a.triplets[7].x_j, b.triplets[7].x_j);
  EXPECT_EQ(a.headings[3].delta_rad, b.headings[3].delta_rad);
  EXPECT_NE(a.triplets[7].x_j, c.triplets[7].x_j);
}

TEST(SyntheticGraph, TripletCovarianceModel) {
  // i at the origin heading +x, j 1 m ahead, k 1 m to the left of j: leg 2 is rotated by j's heading error.
  GridGraphOptions o;
  o.along_sigma_per_m = 0.02;
  o.cross_sigma_per_m = 0.03;
  o.heading_sigma_per_sqrt_m = 0.05;
  const TripletMeasurement m = modelTriplet({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, 0, 1, 2, o);
  EXPECT_TRUE(m.x_j.isApprox(Eigen::Vector2d(1, 0)));
  EXPECT_TRUE(m.x_k.isApprox(Eigen::Vector2d(1, 1)));
  const Eigen::Matrix4d& c = m.covariance;
  EXPECT_NEAR(c(0, 0), 0.02 * 0.02, 1e-15);
  EXPECT_NEAR(c(1, 1), 0.03 * 0.03, 1e-15);
  // k inherits j's error: C_jk = C_jj.
  EXPECT_TRUE((c.topRightCorner<2, 2>().isApprox(c.topLeftCorner<2, 2>(), 1e-12)));
  // x_k: j's along error + δθ·J·(0, 1) = (−δθ, 0) + leg-2 along (y) and cross (−x) errors.
  EXPECT_NEAR(c(2, 2), 0.02 * 0.02 + 0.05 * 0.05 * 1.0 + 0.03 * 0.03, 1e-15);
  EXPECT_NEAR(c(3, 3), 0.03 * 0.03 + 0.02 * 0.02, 1e-15);
  std::string why;
  EXPECT_TRUE(isSymmetricPositiveDefinite(c, &why)) << why;
  // Go-and-return: x_k = 0 and still a positive-definite covariance.
  const TripletMeasurement back = modelTriplet({0, 0, 0}, {1, 0, 0}, {0, 0, 0}, 0, 1, 0, o);
  EXPECT_EQ(back.x_k, Eigen::Vector2d::Zero());
  EXPECT_TRUE(isSymmetricPositiveDefinite(back.covariance, &why)) << why;
}

TEST(SyntheticGraph, SampleGaussianHasTheRequestedCovariance) {
  GridGraphOptions o;
  const Eigen::Matrix4d c = modelTriplet({0, 0, 0.3}, {1, 0.2, 0}, {1.1, 1, 0}, 0, 1, 2, o).covariance;
  Random rng(17);
  const int n = 200000;
  Eigen::Matrix4d sum = Eigen::Matrix4d::Zero();
  Eigen::Vector4d mean = Eigen::Vector4d::Zero();
  for (int s = 0; s < n; ++s) {
    const Eigen::Vector4d x = sampleGaussian(c, &rng);
    mean += x;
    sum += x * x.transpose();
  }
  mean /= n;
  const Eigen::Matrix4d sample = sum / n;
  // Standard error of a sample covariance entry: √((C_aa C_bb + C_ab²)/n); 5 of them.
  for (int a = 0; a < 4; ++a) {
    EXPECT_NEAR(mean[a], 0.0, 5.0 * std::sqrt(c(a, a) / n));
    for (int b = 0; b < 4; ++b) {
      EXPECT_NEAR(sample(a, b), c(a, b), 5.0 * std::sqrt((c(a, a) * c(b, b) + c(a, b) * c(a, b)) / n));
    }
  }
  // A singular PSD covariance is fine (rank 1).
  Eigen::MatrixXd rank1 = Eigen::Vector3d(1, 2, 3) * Eigen::Vector3d(1, 2, 3).transpose();
  const Eigen::VectorXd x = sampleGaussian(rank1, &rng);
  EXPECT_NEAR(x[1], 2.0 * x[0], 1e-9 * (1.0 + std::abs(x[0])));
}

TEST(SyntheticGraph, InvalidOptionsThrow) {
  GridGraphOptions o;
  o.rows = 1;
  EXPECT_THROW(makeGridViewGraph(o), InvalidArgument);
  o = GridGraphOptions{};
  o.spacing_m = 0.0;
  EXPECT_THROW(makeGridViewGraph(o), InvalidArgument);
  o = GridGraphOptions{};
  o.jitter_m = 0.6;
  EXPECT_THROW(makeGridViewGraph(o), InvalidArgument);
  o = GridGraphOptions{};
  o.cross_sigma_per_m = -0.1;
  EXPECT_THROW(makeGridViewGraph(o), InvalidArgument);
  const SyntheticViewGraph s = makeGridViewGraph(GridGraphOptions{});
  EXPECT_THROW(s.makeGraph({}), InvalidArgument);
}

}  // namespace
}  // namespace vgn
