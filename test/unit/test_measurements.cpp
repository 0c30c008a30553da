// The odometry and vision measurements of graph/measurements (paper eqs 10 and 20): the landmark radius,
// vision relations, triplets from relations and from odometry legs, and the paper's odometry noise.
#include "view_graph_nav/graph/measurements.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/graph/synthetic_graph.h"
#include "view_graph_nav/graph/view_graph.h"

namespace vgn {
namespace {

// ---- eq. 20a / 20b on a hand-made graph --------------------------------------------------------------------

TEST(LandmarkRadius, Eq20aIsOdometryDistanceOverLambda) {
  EXPECT_DOUBLE_EQ(landmarkRadiusFromOdometry(0.1, 0.2), 0.5);
  EXPECT_DOUBLE_EQ(landmarkRadiusFromOdometry(0.0, 0.3), 0.0);
  EXPECT_THROW(landmarkRadiusFromOdometry(0.1, 0.0), InvalidArgument);
  EXPECT_THROW(landmarkRadiusFromOdometry(0.1, -0.2), InvalidArgument);
  EXPECT_THROW(landmarkRadiusFromOdometry(-0.1, 0.2), InvalidArgument);
  EXPECT_THROW(landmarkRadiusFromOdometry(std::nan(""), 0.2), InvalidArgument);
  EXPECT_THROW(landmarkRadiusFromOdometry(0.1, std::numeric_limits<double>::infinity()), InvalidArgument);
}

// Chain 0–1–2–3–4 plus the edge 5–0:
//   R_01 = 0.10/0.20 = 0.5, R_12 = 0.12/0.30 = 0.4, R_23 = 0.09/0.15 = 0.6, R_34: λ = 0.005 < min_lambda,
//   R_50 = 0.14/0.20 = 0.7 (stored as (5, 0): orientation must not matter).
std::vector<ScaledEdge> handMadeEdges() {
  return {{0, 1, 0.10, 0.20}, {1, 2, 0.12, 0.30}, {2, 3, 0.09, 0.15}, {3, 4, 0.10, 0.005}, {5, 0, 0.14, 0.20}};
}

TEST(LandmarkRadius, Eq20bAveragesTheEdgesIncidentToEitherEnd) {
  const std::vector<ScaledEdge> edges = handMadeEdges();
  // Link (1, 3): edges at 1: 01 (0.5), 12 (0.4); at 3: 23 (0.6), 34 (excluded, λ too small) → 0.5.
  EXPECT_NEAR(*linkLandmarkRadius(edges, 1, 3, 0.01), 0.5, 1e-12);
  // Link (0, 2): 01 (0.5), 50 (0.7), 12 (0.4), 23 (0.6) → 0.55.
  EXPECT_NEAR(*linkLandmarkRadius(edges, 0, 2, 0.01), 0.55, 1e-12);
  // Link (4, 5): 34 excluded, 50 → 0.7.
  EXPECT_NEAR(*linkLandmarkRadius(edges, 4, 5, 0.01), 0.7, 1e-12);
  // With min_lambda lowered, 34 counts: R_34 = 0.10/0.005 = 20 → link (1, 3): (0.5 + 0.4 + 0.6 + 20) / 4.
  EXPECT_NEAR(*linkLandmarkRadius(edges, 1, 3, 0.001), 21.5 / 4.0, 1e-12);
}

TEST(LandmarkRadius, Eq20bExcludesTheLinkItselfInEitherOrientation) {
  const std::vector<ScaledEdge> edges = handMadeEdges();
  // (1, 2) is itself an edge: 01 (0.5) and 23 (0.6) remain → 0.55; the same asked as (2, 1).
  EXPECT_NEAR(*linkLandmarkRadius(edges, 1, 2, 0.01), 0.55, 1e-12);
  EXPECT_NEAR(*linkLandmarkRadius(edges, 2, 1, 0.01), 0.55, 1e-12);
  // (0, 5) is stored as (5, 0): only 01 (0.5) remains.
  EXPECT_NEAR(*linkLandmarkRadius(edges, 0, 5, 0.01), 0.5, 1e-12);
}

TEST(LandmarkRadius, Eq20bIsEmptyWithoutAQualifyingEdge) {
  const std::vector<ScaledEdge> edges = handMadeEdges();
  EXPECT_FALSE(linkLandmarkRadius(edges, 7, 8, 0.01).has_value());
  EXPECT_NEAR(*linkLandmarkRadius(edges, 3, 4, 0.01), 0.6, 1e-12);  // 34 is the link; 23 remains
  EXPECT_FALSE(linkLandmarkRadius({{3, 4, 0.1, 0.005}}, 4, 9, 0.01).has_value());
  EXPECT_FALSE(linkLandmarkRadius({}, 0, 1, 0.01).has_value());
}

// ---- vision relations, triplets, chains ---------------------------------------------------------------------

TEST(VisionRelation, DistanceIsLambdaTimesRInTheDirectionAlpha) {
  VisionRelationNoise o;
  o.bearing_sigma_deg = 10.0;
  o.distance_sigma_fraction = 0.3;
  o.rotation_sigma_deg = 5.0;
  o.min_position_sigma_m = 0.001;
  VisionMeasurement m;
  m.a = 3;
  m.b = 9;
  m.alpha_rad = kPi / 2;
  m.psi_rad = 0.2;
  m.lambda = 0.2;
  const PoseRelation r = visionRelation(m, 0.5, o);
  EXPECT_EQ(r.from, 3);
  EXPECT_EQ(r.to, 9);
  EXPECT_NEAR(r.delta.x, 0.0, 1e-12);
  EXPECT_NEAR(r.delta.y, 0.1, 1e-12);
  EXPECT_NEAR(r.delta.theta, 0.2, 1e-12);
  // Along the direction (y): σ = 0.3·0.1; across (x): σ = 0.1·10°.
  EXPECT_NEAR(r.covariance(1, 1), 0.03 * 0.03, 1e-12);
  EXPECT_NEAR(r.covariance(0, 0), std::pow(0.1 * degToRad(10.0), 2), 1e-12);
  EXPECT_NEAR(r.covariance(0, 1), 0.0, 1e-12);
  EXPECT_NEAR(r.covariance(2, 2), std::pow(degToRad(5.0), 2), 1e-12);
  // A reference distance (vision_sigma_from_mean_distance) sets the standard deviations, not the mean.
  const PoseRelation referenced = visionRelation(m, 0.5, o, 0.2);
  EXPECT_NEAR(referenced.delta.y, 0.1, 1e-12);
  EXPECT_NEAR(referenced.covariance(1, 1), 0.06 * 0.06, 1e-12);
  EXPECT_NEAR(referenced.covariance(0, 0), std::pow(0.2 * degToRad(10.0), 2), 1e-12);
  // λ = 0: the floor keeps the covariance positive-definite.
  m.lambda = 0.0;
  const PoseRelation zero = visionRelation(m, 0.5, o);
  EXPECT_NEAR(zero.covariance(0, 0), 1e-6, 1e-15);
  EXPECT_NEAR(zero.covariance(1, 1), 1e-6, 1e-15);
  EXPECT_THROW(visionRelation(m, 0.0, o), InvalidArgument);
}

PoseRelation exactRelation(const std::vector<Pose2>& poses, NodeId from, NodeId to, double sigma) {
  PoseRelation r;
  r.from = from;
  r.to = to;
  r.delta = between(poses[from], poses[to]);
  r.covariance = Eigen::Vector3d(sigma * sigma, 2.0 * sigma * sigma, 0.5 * sigma * sigma).asDiagonal();
  return r;
}

TEST(TripletsFromRelations, ExactRelationsGiveTheTruePositionsInEitherOrientation) {
  const std::vector<Pose2> poses{{0.0, 0.0, 0.3}, {0.1, 0.05, 1.0}, {0.12, 0.2, 2.0}, {-0.05, 0.1, -2.5}};
  // 0→1, 2→1 (reversed), 1→3, 3→0.
  const std::vector<PoseRelation> relations{exactRelation(poses, 0, 1, 0.01), exactRelation(poses, 2, 1, 0.01),
                                            exactRelation(poses, 1, 3, 0.01), exactRelation(poses, 3, 0, 0.01)};
  const std::vector<TripletMeasurement> triplets = tripletsFromRelations(relations);
  // Pairs at node 1: {0,2}, {0,3}, {2,3}; at 0: {1,3}; at 3: {0,1}; at 2: none → 5 triplets with i < k.
  ASSERT_EQ(triplets.size(), 5u);
  for (const TripletMeasurement& t : triplets) {
    EXPECT_LT(t.i, t.k);
    EXPECT_NE(t.i, t.j);
    EXPECT_TRUE((t.x_j - between(poses[t.i], poses[t.j]).position()).norm() < 1e-12);
    EXPECT_TRUE((t.x_k - between(poses[t.i], poses[t.k]).position()).norm() < 1e-12);
    std::string why;
    EXPECT_TRUE(isSymmetricPositiveDefinite(t.covariance, &why)) << why;
  }
  const auto skipped = tripletsFromRelations(relations, [](NodeId, NodeId j, NodeId) { return j == 1; });
  EXPECT_EQ(skipped.size(), 2u);
}

TEST(TripletsFromRelations, CovarianceMatchesMonteCarloOfTheComposition) {
  // Relations 0→1 and 2→1 (the second reversed), triplet (0, 1, 2): sample relation noise, recompute.
  const std::vector<Pose2> poses{{0.0, 0.0, 0.0}, {0.1, 0.02, 0.8}, {0.15, 0.12, 1.9}};
  const std::vector<PoseRelation> relations{exactRelation(poses, 0, 1, 0.004), exactRelation(poses, 2, 1, 0.006)};
  const std::vector<TripletMeasurement> triplets = tripletsFromRelations(relations);
  ASSERT_EQ(triplets.size(), 1u);
  const TripletMeasurement& t = triplets[0];
  Random rng(42);
  const int samples = 40000;
  Eigen::Matrix4d second = Eigen::Matrix4d::Zero();
  Eigen::Vector4d mean = Eigen::Vector4d::Zero();
  for (int s = 0; s < samples; ++s) {
    const Eigen::VectorXd n1 = sampleGaussian(relations[0].covariance, &rng);
    const Eigen::VectorXd n2 = sampleGaussian(relations[1].covariance, &rng);
    const Pose2 t01 = Pose2::fromVector(relations[0].delta.vector() + n1);
    const Pose2 t12 = inverse(Pose2::fromVector(relations[1].delta.vector() + n2));
    const Pose2 t02 = compose(t01, t12);
    const Eigen::Vector4d x(t01.x, t01.y, t02.x, t02.y);
    mean += x;
    second += x * x.transpose();
  }
  mean /= samples;
  const Eigen::Matrix4d empirical = second / samples - mean * mean.transpose();
  // Linearisation error is O(σ_θ²) ≈ 1e-4 relative; the sampling error of a variance is √(2/N) ≈ 0.7 %.
  // Compare every entry to 4 % of the largest variance.
  const double scale = t.covariance.diagonal().maxCoeff();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(t.covariance(r, c), empirical(r, c), 0.04 * scale) << r << "," << c;
  }
}

// Two independently measured legs (two `move` goals) composed into a triplet: positions by composition,
// covariance against sampling the two legs.
TEST(TripletFromLegs, PositionsComposeAndCovarianceMatchesSampling) {
  OdometryLeg a;
  a.from = 3;
  a.to = 4;
  a.delta = {0.09, 0.01, 0.4};
  a.covariance = Eigen::Vector3d(4e-5, 9e-5, 2e-3).asDiagonal();
  OdometryLeg b = a;
  b.from = 4;
  b.to = 5;
  b.delta = {0.08, -0.02, 0.3};
  const TripletMeasurement t = tripletFromLegs(a, b);
  EXPECT_EQ(t.i, 3);
  EXPECT_EQ(t.j, 4);
  EXPECT_EQ(t.k, 5);
  const Pose2 k = compose(a.delta, b.delta);
  EXPECT_NEAR(t.x_j.x(), 0.09, 1e-12);
  EXPECT_NEAR(t.x_k.x(), k.x, 1e-12);
  EXPECT_NEAR(t.x_k.y(), k.y, 1e-12);
  Random rng(17);
  const int n = 40000;
  Eigen::Matrix4d sum = Eigen::Matrix4d::Zero();
  for (int s = 0; s < n; ++s) {
    const Pose2 pa{a.delta.x + rng.gaussian(std::sqrt(a.covariance(0, 0))),
                   a.delta.y + rng.gaussian(std::sqrt(a.covariance(1, 1))),
                   a.delta.theta + rng.gaussian(std::sqrt(a.covariance(2, 2)))};
    const Pose2 pb{b.delta.x + rng.gaussian(std::sqrt(b.covariance(0, 0))),
                   b.delta.y + rng.gaussian(std::sqrt(b.covariance(1, 1))),
                   b.delta.theta + rng.gaussian(std::sqrt(b.covariance(2, 2)))};
    const Pose2 pk = compose(pa, pb);
    Eigen::Vector4d d(pa.x - t.x_j.x(), pa.y - t.x_j.y(), pk.x - t.x_k.x(), pk.y - t.x_k.y());
    sum += d * d.transpose();
  }
  const Eigen::Matrix4d sample = sum / n;
  // First order vs sampled: the diagonal within 5 % (3.5 standard errors of a variance at N = 40 000 is
  // 2.5 %, plus the small curvature of the composition at these noise levels).
  for (int r = 0; r < 4; ++r) EXPECT_NEAR(sample(r, r), t.covariance(r, r), 0.05 * t.covariance(r, r)) << r;
  // The cross-covariance of x_j and x_k is what the triplet objective needs (notes §3): present and right.
  EXPECT_NEAR(sample(1, 3), t.covariance(1, 3), 0.05 * std::abs(t.covariance(1, 3)));
  EXPECT_GT(std::abs(t.covariance(1, 3)), 0.5 * t.covariance(1, 1));
  OdometryLeg c = b;
  c.from = 7;
  EXPECT_THROW(tripletFromLegs(a, c), InvalidArgument);
}

TEST(NoisyLeg, AddsThePapersNoiseAndItsCovariance) {
  Random rng(3);
  const Pose2 raw{0.1, 0.0, 0.2};
  const Eigen::Matrix3d raw_cov = 1e-6 * Eigen::Matrix3d::Identity();
  double sum_x2 = 0.0;
  const int n = 20000;
  OdometryLeg leg;
  for (int s = 0; s < n; ++s) {
    leg = noisyLeg(0, 1, raw, raw_cov, 0.1, rng);
    sum_x2 += (leg.delta.x - raw.x) * (leg.delta.x - raw.x);
  }
  EXPECT_NEAR(leg.noise_covariance(0, 0), 1e-4, 1e-12);           // (0.1 · 0.1 m)²
  EXPECT_NEAR(leg.covariance(0, 0), 1e-4 + 1e-6 + 1e-10, 1e-12);
  EXPECT_NEAR(leg.noise_covariance(2, 2), 4e-4, 1e-12);           // (0.1 · 0.2 rad)²
  EXPECT_NEAR(sum_x2 / n, 1e-4, 0.05e-4);
}

}  // namespace
}  // namespace vgn
