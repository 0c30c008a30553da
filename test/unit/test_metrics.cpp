#include "view_graph_nav/experiments/metrics.h"

#include <cmath>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"

namespace vgn {
namespace {

std::vector<Pose2> someTruth() {
  std::vector<Pose2> truth;
  for (int i = 0; i < 12; ++i) truth.push_back({0.1 * i * std::cos(0.5 * i), 0.1 * i * std::sin(0.5 * i), 0.3 * i});
  return truth;
}

std::vector<Pose2> transformed(const std::vector<Pose2>& poses, double scale, double rot, const Eigen::Vector2d& t) {
  std::vector<Pose2> out;
  for (const Pose2& p : poses) {
    const Eigen::Vector2d q = scale * (rotation(rot) * p.position()) + t;
    out.push_back({q.x(), q.y(), wrapAngle(p.theta + rot)});
  }
  return out;
}

TEST(Metrics, RigidAlignmentRemovesAnExactRigidMotion) {
  const std::vector<Pose2> truth = someTruth();
  // estimate = truth moved by a rigid motion; aligning must undo it exactly.
  const std::vector<Pose2> estimate = transformed(truth, 1.0, 0.7, {0.3, -1.1});
  const PoseErrors e = poseErrors(estimate, truth, false);
  EXPECT_NEAR(e.position_rmse_m, 0.0, 1e-12);
  EXPECT_NEAR(e.heading_rmse_rad, 0.0, 1e-12);
  EXPECT_NEAR(e.max_heading_error_rad, 0.0, 1e-12);
  EXPECT_NEAR(e.alignment.rotation_rad, -0.7, 1e-12);
  // One heading off by 0.3 rad (positions untouched, so the alignment stays): the maximum
  // is that node's wrapped error, the RMSE its share.
  std::vector<Pose2> turned = estimate;
  turned[1].theta = wrapAngle(turned[1].theta + 0.3);
  const PoseErrors one = poseErrors(turned, truth, false);
  EXPECT_NEAR(one.max_heading_error_rad, 0.3, 1e-9);
  EXPECT_NEAR(one.heading_rmse_rad, 0.3 / std::sqrt(static_cast<double>(truth.size())), 1e-9);
  EXPECT_DOUBLE_EQ(e.alignment.scale, 1.0);
}

TEST(Metrics, ScaleErrorCountsRigidlyButNotAfterSimilarityAlignment) {
  const std::vector<Pose2> truth = someTruth();
  const std::vector<Pose2> estimate = transformed(truth, 0.5, -0.4, {1.0, 2.0});
  const PoseErrors rigid = poseErrors(estimate, truth, false);
  const PoseErrors similar = poseErrors(estimate, truth, true);
  EXPECT_GT(rigid.position_rmse_m, 0.1);
  EXPECT_NEAR(similar.position_rmse_m, 0.0, 1e-12);
  EXPECT_NEAR(similar.alignment.scale, 2.0, 1e-12);  // the factor that maps the estimate onto the truth
  EXPECT_NEAR(similar.heading_rmse_rad, 0.0, 1e-12);
  // The rigid RMSE of a half-size copy: after the best rigid fit, the residual is the centred truth
  // scaled by (1 − 0.5), so RMSE = 0.5 · RMS distance of the truth from its centroid.
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const Pose2& p : truth) c += p.position();
  c /= static_cast<double>(truth.size());
  double ss = 0.0;
  for (const Pose2& p : truth) ss += (p.position() - c).squaredNorm();
  EXPECT_NEAR(rigid.position_rmse_m, 0.5 * std::sqrt(ss / static_cast<double>(truth.size())), 1e-12);
}

TEST(Metrics, NoisyEstimateRmseMatchesTheNoise) {
  const std::vector<Pose2> truth = someTruth();
  Random rng(5);
  std::vector<Pose2> estimate = truth;
  double ss = 0.0;
  for (Pose2& p : estimate) {
    const double dx = rng.gaussian(0.01);
    const double dy = rng.gaussian(0.01);
    p.x += dx;
    p.y += dy;
    ss += dx * dx + dy * dy;
  }
  // Alignment can only reduce the error below the raw RMSE.
  EXPECT_LE(poseErrors(estimate, truth, false).position_rmse_m, std::sqrt(ss / 12.0) + 1e-15);
  EXPECT_GT(poseErrors(estimate, truth, false).position_rmse_m, 0.3 * std::sqrt(ss / 12.0));
}

TEST(Metrics, InvalidInputsAreRefused) {
  EXPECT_THROW(alignPositions({{0, 0}}, {{0, 0}}, false), InvalidArgument);
  EXPECT_THROW(alignPositions({{0, 0}, {0, 0}}, {{0, 0}, {1, 0}}, true), InvalidArgument);
  EXPECT_THROW(alignPositions({{0, 0}, {1, 0}}, {{0, 0}}, true), InvalidArgument);
}

}  // namespace
}  // namespace vgn
