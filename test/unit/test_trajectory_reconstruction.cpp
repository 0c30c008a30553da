#include "view_graph_nav/experiments/trajectory_reconstruction.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/graph/synthetic_graph.h"

#ifndef VGN_SOURCE_DIR
#error "VGN_SOURCE_DIR must name the repository root"
#endif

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
  ReconstructionOptions o;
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

TEST(ChainRelations, ComposesInOrderAndRefusesGaps) {
  const std::vector<Pose2> poses{{0.2, -0.1, 0.5}, {0.3, 0.0, 1.2}, {0.25, 0.2, 2.8}, {0.0, 0.3, -2.9}};
  std::vector<PoseRelation> relations;
  for (int i = 0; i < 3; ++i) relations.push_back(exactRelation(poses, i, i + 1, 0.01));
  const std::vector<Pose2> chain = chainRelations(poses[0], relations);
  ASSERT_EQ(chain.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(chain[i].x, poses[i].x, 1e-12);
    EXPECT_NEAR(chain[i].y, poses[i].y, 1e-12);
    EXPECT_NEAR(wrapAngle(chain[i].theta - poses[i].theta), 0.0, 1e-12);
  }
  std::swap(relations[0], relations[1]);
  EXPECT_THROW(chainRelations(poses[0], relations), InvalidArgument);
}

TEST(ReconstructionOptions, ValidateNamesTheField) {
  ReconstructionOptions o;
  EXPECT_NO_THROW(o.validate());
  o.max_radius_m = o.start_radius_m;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = ReconstructionOptions();
  o.odometry_noise_fraction = -0.1;
  try {
    o.validate();
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("odometry_noise_fraction"), std::string::npos);
  }
  o = ReconstructionOptions();
  o.landmark_radius_m = 0.0;
  EXPECT_THROW(o.validate(), InvalidArgument);
}

TEST(ConditionName, FourDistinctNames) {
  ASSERT_EQ(allConditions().size(), 4u);
  EXPECT_EQ(conditionName(ReconstructionCondition::kVisionChained), "vision_chained");
  EXPECT_EQ(conditionName(ReconstructionCondition::kVisionOptimised), "vision_optimised");
  EXPECT_EQ(conditionName(ReconstructionCondition::kCombinedChained), "combined_chained");
  EXPECT_EQ(conditionName(ReconstructionCondition::kCombinedOptimised), "combined_optimised");
}

// ---- a small recorded data set ------------------------------------------------------------------------------

ReconstructionOptions smallOptions() {
  ReconstructionOptions o;
  o.max_radius_m = 0.30;  // 2.5 turns, ≈ 2.9 m of path, ≈ 32 nodes
  return o;
}

class RecordedSpiral : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    arena_ = new Arena(loadArena(std::string(VGN_SOURCE_DIR) + "/config/arenas/toyhouses_140x120.yaml"));
    robot_ = new RobotDescription(loadRobotDescription(std::string(VGN_SOURCE_DIR) + "/config/robot.yaml"));
    record_ = new ReconstructionRecord(recordSpiral(*arena_, *robot_, smallOptions(), 3));
    results_ = new std::vector<ReconstructionResult>(reconstructAll(*record_));
  }
  static void TearDownTestSuite() {
    delete results_;
    delete record_;
    delete robot_;
    delete arena_;
  }
  static const ReconstructionResult& result(ReconstructionCondition c) {
    return (*results_)[static_cast<std::size_t>(c)];
  }
  static Arena* arena_;
  static RobotDescription* robot_;
  static ReconstructionRecord* record_;
  static std::vector<ReconstructionResult>* results_;
};
Arena* RecordedSpiral::arena_ = nullptr;
RobotDescription* RecordedSpiral::robot_ = nullptr;
ReconstructionRecord* RecordedSpiral::record_ = nullptr;
std::vector<ReconstructionResult>* RecordedSpiral::results_ = nullptr;

TEST_F(RecordedSpiral, NodesEveryNodeSpacingOfOdometryPath) {
  const ReconstructionRecord& r = *record_;
  const int n = static_cast<int>(r.nodes.size());
  ASSERT_GE(n, 20);
  EXPECT_NEAR(r.nodes[0].true_pose.x, arena_->start.x, 1e-9);
  EXPECT_NEAR(r.nodes[0].true_pose.y, arena_->start.y, 1e-9);
  for (int i = 1; i < n; ++i) {
    // The node is recorded at the first encoder reading past k·spacing (a reading covers < 2 mm at 4 cm/s).
    EXPECT_NEAR(r.nodes[i].path_m, i * r.options.node_spacing_m, 0.003) << i;
    // True positions stay within the spiral's radius plus the pure pursuit's and odometry's errors.
    EXPECT_LT((r.nodes[i].true_pose.position() - arena_->start.position()).norm(), r.options.max_radius_m + 0.05);
    EXPECT_EQ(r.nodes[i].snapshot.size(), robot_->camera.pixels);
  }
  EXPECT_EQ(static_cast<int>(r.odometry.size()), n - 1);
  EXPECT_EQ(static_cast<int>(r.consecutive_vision.size()), n - 1);
  EXPECT_EQ(static_cast<int>(r.odometry_triplets.size()), n - 2);
}

TEST_F(RecordedSpiral, OdometryLegsCarryTenPercentNoiseAndItsCovariance) {
  const ReconstructionRecord& r = *record_;
  double sum_sq = 0.0;
  int count = 0;
  for (const OdometryLeg& leg : r.odometry) {
    const Pose2 truth = between(r.nodes[leg.from].true_pose, r.nodes[leg.to].true_pose);
    // Normalised error of x and y (σ = 0.1·d each; the simulated encoder error is ≈ 1 mm here, far smaller).
    const double sigma = r.options.odometry_noise_fraction * truth.position().norm();
    sum_sq += std::pow((leg.delta.x - truth.x) / sigma, 2) + std::pow((leg.delta.y - truth.y) / sigma, 2);
    count += 2;
    EXPECT_NEAR(leg.noise_covariance(0, 0), sigma * sigma, 0.3 * sigma * sigma);
    EXPECT_TRUE((leg.covariance - leg.noise_covariance).diagonal().minCoeff() > 0.0);
  }
  // χ²/dof of ≈ 60 samples: 1 ± 0.18 (1σ); accept [0.5, 1.6].
  const double chi2 = sum_sq / count;
  EXPECT_GT(chi2, 0.5);
  EXPECT_LT(chi2, 1.6);
}

TEST_F(RecordedSpiral, OdometryTripletsAreTheComposedLegs) {
  const ReconstructionRecord& r = *record_;
  for (const TripletMeasurement& t : r.odometry_triplets) {
    ASSERT_EQ(t.j, t.i + 1);
    ASSERT_EQ(t.k, t.i + 2);
    const OdometryLeg& a = r.odometry[t.i];
    const OdometryLeg& b = r.odometry[t.j];
    EXPECT_TRUE((t.x_j - a.delta.position()).norm() < 1e-12);
    EXPECT_TRUE((t.x_k - compose(a.delta, b.delta).position()).norm() < 1e-12);
    std::string why;
    EXPECT_TRUE(isSymmetricPositiveDefinite(t.covariance, &why)) << why;
    // The joint covariance's first block is the first leg's position covariance.
    EXPECT_NEAR(t.covariance(0, 0), a.covariance(0, 0), 1e-9 + 1e-6 * a.covariance(0, 0));
    // x_k inherits x_j's error: the cross-covariance is positive along the shared axis.
    EXPECT_GT(t.covariance(0, 2) + t.covariance(1, 3), 0.0);
  }
}

TEST_F(RecordedSpiral, LinksJoinNearNodesOfThePreviousTurn) {
  const ReconstructionRecord& r = *record_;
  ASSERT_GE(r.links.size(), 10u);
  for (const VisionMeasurement& m : r.links) {
    EXPECT_LT(m.a + 1, m.b);
    const double d = (r.nodes[m.a].true_pose.position() - r.nodes[m.b].true_pose.position()).norm();
    EXPECT_LT(d, r.options.max_link_distance_m);
    EXPECT_GT(m.lambda, 0.0);
  }
}

TEST_F(RecordedSpiral, WarpingRelationsPointTheRightWay) {
  // The consecutive warping directions agree with the true bearings (median error below 10°).
  const ReconstructionRecord& r = *record_;
  std::vector<double> errors;
  for (const VisionMeasurement& m : r.consecutive_vision) {
    const Pose2 truth = between(r.nodes[m.a].true_pose, r.nodes[m.b].true_pose);
    errors.push_back(std::abs(wrapAngle(m.alpha_rad - std::atan2(truth.y, truth.x))));
  }
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  EXPECT_LT(errors[errors.size() / 2], degToRad(10.0));
}

TEST_F(RecordedSpiral, SameSeedSameRecord) {
  const ReconstructionRecord again = recordSpiral(*arena_, *robot_, smallOptions(), 3);
  ASSERT_EQ(again.nodes.size(), record_->nodes.size());
  for (std::size_t i = 0; i < again.nodes.size(); ++i) {
    EXPECT_EQ(again.nodes[i].true_pose.x, record_->nodes[i].true_pose.x);
    EXPECT_EQ(again.nodes[i].snapshot.values, record_->nodes[i].snapshot.values);
  }
  ASSERT_EQ(again.links.size(), record_->links.size());
  for (std::size_t i = 0; i < again.links.size(); ++i) EXPECT_EQ(again.links[i].lambda, record_->links[i].lambda);
}

TEST_F(RecordedSpiral, ConditionsOrderAsInThePaper) {
  const ReconstructionResult& a = result(ReconstructionCondition::kVisionChained);
  const ReconstructionResult& b = result(ReconstructionCondition::kVisionOptimised);
  const ReconstructionResult& c = result(ReconstructionCondition::kCombinedChained);
  const ReconstructionResult& d = result(ReconstructionCondition::kCombinedOptimised);
  for (const ReconstructionResult* res : {&a, &b, &c, &d}) {
    EXPECT_EQ(res->estimate.size(), record_->nodes.size());
    EXPECT_NEAR(res->estimate[0].x, record_->nodes[0].odometry_pose.x, 1e-9);  // node 0 is the gauge
    EXPECT_GE(res->rigid.position_rmse_m, res->similarity.position_rmse_m - 1e-12);
  }
  EXPECT_TRUE(b.report.converged) << b.report.message;
  EXPECT_TRUE(d.report.converged) << d.report.message;
  // Fig. 7: optimisation removes the error accumulation of the chains; b keeps the shape (similarity RMSE)
  // but not the scale; d gets both.
  EXPECT_LT(b.similarity.position_rmse_m, a.similarity.position_rmse_m);
  EXPECT_LT(d.rigid.position_rmse_m, c.rigid.position_rmse_m);
  EXPECT_LT(d.rigid.position_rmse_m, b.rigid.position_rmse_m);
  EXPECT_LT(d.rigid.position_rmse_m, 0.03);
  EXPECT_NEAR(d.scale, 1.0, 0.06);
  // The scale is estimate size / true size: with R = 0.5 m (below the houses' distance) b comes out small.
  EXPECT_LT(b.scale, 0.97);
  // Headings: the optimised headings share the gauge of the positions.
  EXPECT_LT(d.rigid.heading_rmse_rad, degToRad(8.0));
  // Condition d adapts R per link from odometry (eq. 20b): values near the houses' distance (0.3–0.9 m).
  ASSERT_EQ(d.link_landmark_radii_m.size(), record_->links.size());
  for (double radius : d.link_landmark_radii_m) {
    EXPECT_GT(radius, 0.2);
    EXPECT_LT(radius, 1.2);
  }
  EXPECT_GT(d.triplets, b.triplets / 2);
}

TEST_F(RecordedSpiral, PerRelationDistanceSigmasKeepTheOrdering) {
  ReconstructionRecord variant = *record_;
  variant.options.vision_sigma_from_mean_distance = false;
  const ReconstructionResult c = reconstruct(variant, ReconstructionCondition::kCombinedChained);
  const ReconstructionResult d = reconstruct(variant, ReconstructionCondition::kCombinedOptimised);
  EXPECT_TRUE(d.report.converged);
  EXPECT_LT(d.rigid.position_rmse_m, c.rigid.position_rmse_m);
  EXPECT_NEAR(d.scale, 1.0, 0.06);
  // The chain does not use vision, so it is unchanged.
  EXPECT_EQ(c.rigid.position_rmse_m, result(ReconstructionCondition::kCombinedChained).rigid.position_rmse_m);
}

TEST_F(RecordedSpiral, ScaleIsEstimateOverTruth) {
  // Scaling the estimate up by 2 doubles the reported scale and leaves the similarity RMSE ×1.
  ReconstructionRecord doubled = *record_;
  const ReconstructionResult c = result(ReconstructionCondition::kCombinedChained);
  for (OdometryLeg& leg : doubled.odometry) {
    leg.delta.x *= 2.0;
    leg.delta.y *= 2.0;
  }
  const ReconstructionResult c2 = reconstruct(doubled, ReconstructionCondition::kCombinedChained);
  EXPECT_NEAR(c2.scale, 2.0 * c.scale, 1e-9);
  EXPECT_NEAR(c2.similarity.position_rmse_m, c.similarity.position_rmse_m, 1e-9);
}

TEST_F(RecordedSpiral, MalformedRecordIsRefused) {
  ReconstructionRecord broken = *record_;
  broken.odometry.pop_back();
  EXPECT_THROW(reconstruct(broken, ReconstructionCondition::kCombinedChained), InvalidArgument);
  broken = *record_;
  broken.links.push_back({0, 1000, 0.0, 0.0, 0.1, 0.0});
  EXPECT_THROW(reconstruct(broken, ReconstructionCondition::kCombinedOptimised), InvalidArgument);
}

TEST_F(RecordedSpiral, WritesTheResultFolder) {
  const std::string folder = (std::filesystem::temp_directory_path() / "vgn_test_reconstruction").string();
  std::filesystem::remove_all(folder);
  writeReconstructionResults(*record_, *results_, folder);
  for (const char* name : {"fig7.png", "table.csv", "summary.yaml", "nodes_truth.tum", "nodes_vision_chained.tum",
                           "nodes_vision_optimised.tum", "nodes_combined_chained.tum",
                           "nodes_combined_optimised.tum"}) {
    EXPECT_TRUE(std::filesystem::exists(folder + "/" + name)) << name;
  }
  std::ifstream table(folder + "/table.csv");
  std::string line;
  std::getline(table, line);
  EXPECT_EQ(line, "condition,rmse_rigid_cm,rmse_similarity_cm,scale,heading_rmse_deg");
  int rows = 0;
  while (std::getline(table, line)) {
    ++rows;
    if (line.rfind("combined_optimised,", 0) == 0) {
      std::stringstream ss(line.substr(line.find(',') + 1));
      double rigid_cm = 0.0;
      ss >> rigid_cm;
      EXPECT_NEAR(rigid_cm, 100.0 * result(ReconstructionCondition::kCombinedOptimised).rigid.position_rmse_m, 1e-3);
    }
  }
  EXPECT_EQ(rows, 4);
  // One TUM line per node plus the header comment.
  std::ifstream tum(folder + "/nodes_combined_optimised.tum");
  int lines = 0;
  while (std::getline(tum, line)) ++lines;
  EXPECT_EQ(lines, static_cast<int>(record_->nodes.size()) + 1);
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace vgn

namespace vgn {
namespace {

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
