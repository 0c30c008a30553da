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

TEST(ChainRelations, ComposesInOrderAndRefusesGaps) {
  const std::vector<Pose2> poses{{0.2, -0.1, 0.5}, {0.3, 0.0, 1.2}, {0.25, 0.2, 2.8}, {0.0, 0.3, -2.9}};
  std::vector<PoseRelation> relations;
  for (int i = 0; i < 3; ++i) {
    relations.push_back({i, i + 1, between(poses[i], poses[i + 1]), 1e-4 * Eigen::Matrix3d::Identity()});
  }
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
    EXPECT_EQ(std::string(e.what()),
              "ReconstructionOptions: odometry_noise_fraction: expected a non-negative finite number, got -0.1");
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
  // The paper's Fig. 9 claim on this spiral (Fig. 6(b)): no node heading more than 10° off.
  EXPECT_LT(d.rigid.max_heading_error_rad, degToRad(10.0));
  EXPECT_GE(d.rigid.max_heading_error_rad, d.rigid.heading_rmse_rad);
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
  EXPECT_EQ(line, "condition,rmse_rigid_cm,rmse_similarity_cm,scale,heading_rmse_deg,heading_max_deg");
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
