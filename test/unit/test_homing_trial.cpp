#include "view_graph_nav/experiments/homing_trial.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"

namespace vgn {
namespace {

const std::string kConfig = std::string(VGN_SOURCE_DIR) + "/config";

class HomingTrialTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    arena_ = new Arena(loadArena(kConfig + "/arenas/cluttered_300x300.yaml"));
    robot_ = new RobotDescription(loadRobotDescription(kConfig + "/robot.yaml"));
    runner_ = new HomingTrialRunner(*arena_, *robot_, HomingTrialOptions{});
  }
  static void TearDownTestSuite() {
    delete runner_;
    delete robot_;
    delete arena_;
  }

  // The place: the centre of the arena, in a 60 cm obstacle-free disc.
  static constexpr Pose2 kPlace{0.0, 0.0, 0.3};

  // The region of uncertainty U (eq. 6) around the place, measured like the catchment map does: the
  // farthest point of a 5 mm grid within 8 cm where the warping of a noisy view at a random heading
  // against the snapshot gives ρ* = 0.
  static double uncertaintyMaxDistance(const Snapshot& snapshot, int* count = nullptr) {
    Random rng(99);
    double farthest = 0.0;
    if (count) *count = 0;
    for (int j = -16; j <= 16; ++j) {
      for (int i = -16; i <= 16; ++i) {
        const Eigen::Vector2d d(0.005 * i, 0.005 * j);
        if (d.norm() > 0.08) continue;
        const Pose2 p{kPlace.x + d.x(), kPlace.y + d.y(), rng.uniform(-kPi, kPi)};
        const HomingEstimate e =
            runner_->homing()->estimate(snapshot, runner_->recordSnapshot(p, rng.childSeed()));
        if (e.distance_ratio <= 1e-12) {
          farthest = std::max(farthest, d.norm());
          if (count) ++*count;
        }
      }
    }
    return farthest;
  }

  static Arena* arena_;
  static RobotDescription* robot_;
  static HomingTrialRunner* runner_;
};

Arena* HomingTrialTest::arena_ = nullptr;
RobotDescription* HomingTrialTest::robot_ = nullptr;
HomingTrialRunner* HomingTrialTest::runner_ = nullptr;
constexpr Pose2 HomingTrialTest::kPlace;

TEST_F(HomingTrialTest, TrialsFrom20cmInOpenSpaceEndInTheRegionOfUncertainty) {
  const HomingTarget target{kPlace, runner_->recordSnapshot(kPlace, 5)};
  int u_count = 0;
  const double u_max = uncertaintyMaxDistance(target.snapshot, &u_count);
  const double u_radius = std::sqrt(u_count * 0.005 * 0.005 / kPi);  // the disc of equal area
  // U is a few centimetres wide here (measured 2–4 cm); a 1 cm floor keeps the bound meaningful.
  ASSERT_GT(u_max, 0.005);
  ASSERT_LT(u_max, 0.08);
  // A trial ends where the robot saw ρ* = 0 twice, i.e. inside U as the robot sees it. The measured U
  // is one noise draw per grid point, so its rim is sampled, not exact: allow one grid diagonal
  // (7 mm) plus 3 mm for the noise that decides the rim.
  const double bound = u_max + 0.010;
  std::vector<double> errors;
  Random rng(3);
  for (int k = 0; k < 8; ++k) {
    const double a = k * kTwoPi / 8.0;
    const Pose2 start{kPlace.x + 0.2 * std::cos(a), kPlace.y + 0.2 * std::sin(a), rng.uniform(-kPi, kPi)};
    const HomingTrialResult r = runner_->run(target, start, rng.childSeed());
    SCOPED_TRACE("start " + std::to_string(k));
    ASSERT_TRUE(r.success) << r.message;
    EXPECT_FALSE(r.timed_out);
    EXPECT_EQ(r.reason, HomingFailure::kNone);
    EXPECT_LE(r.final_error_m, bound) << "U max distance " << u_max;
    errors.push_back(r.final_error_m);
    EXPECT_EQ(r.contact_steps, 0);
    EXPECT_EQ(r.avoidance_episodes, 0);
    // 20 cm in 5 cm steps, then the fine steps: far fewer than the 40 allowed.
    EXPECT_LE(r.iterations, 20);
    // The heading offset of eq. 15 estimates the true heading difference (5° pixels, parabolic peak).
    ASSERT_TRUE(r.has_heading_offset);
    EXPECT_LT(std::abs(wrapAngle(r.heading_offset_rad - r.final_heading_error_rad)), degToRad(3.0));
    // The relative path integrator's pose change vs the truth. The encoders' random error
    // (config/robot.yaml) gives ≈ 1° of heading error per 90° turn and per 5 cm, so after ≈ 10 turns
    // and 25 cm σ_θ ≈ 3° and, over the 20 cm lever, σ ≈ 1 cm of position: 3 cm is 3σ. The reported
    // covariance (the notes' 10 % model, more than the simulated encoders' error) must cover it.
    const Eigen::Vector2d e = r.pose_change.position() - r.true_pose_change.position();
    EXPECT_LT(e.norm(), 0.03);
    const Eigen::Matrix2d c = r.pose_change_covariance.topLeftCorner<2, 2>();
    EXPECT_LT(e.dot(c.ldlt().solve(e)), 13.8);  // χ²(2) at 99.9 %
    // The recorded path starts at the start and ends at the final pose.
    ASSERT_GE(r.path.size(), 2u);
    EXPECT_NEAR(r.path.front().pose.x, start.x, 1e-6);  // Box2D's scaled units round
    EXPECT_EQ(r.path.back().pose.x, r.final_pose.x);
    EXPECT_GT(r.snapshots_rendered, r.iterations - 1);
    EXPECT_LE(r.snapshots_rendered, r.iterations + 2);  // on demand: one per iteration
  }
  // The robot stops as soon as it enters U (§2): it ends near U's rim, and U is a blob of radius
  // r_U around the place, possibly off centre by up to r_U — so typically within 2 r_U.
  std::nth_element(errors.begin(), errors.begin() + 4, errors.end());
  EXPECT_LE(errors[4], 2.0 * u_radius) << "U radius " << u_radius;
}

TEST_F(HomingTrialTest, SameSeedSameTrialBitForBit) {
  const HomingTarget target{kPlace, runner_->recordSnapshot(kPlace, 5)};
  const Pose2 start{0.15, -0.1, 2.0};
  const HomingTrialResult a = runner_->run(target, start, 11);
  const HomingTrialResult b = runner_->run(target, start, 11);
  EXPECT_EQ(a.final_pose.x, b.final_pose.x);
  EXPECT_EQ(a.final_pose.y, b.final_pose.y);
  EXPECT_EQ(a.final_pose.theta, b.final_pose.theta);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.duration_s, b.duration_s);
  ASSERT_EQ(a.path.size(), b.path.size());
  const HomingTrialResult c = runner_->run(target, start, 12);
  EXPECT_NE(a.final_pose.x, c.final_pose.x);  // other image and encoder noise
  // The convenience function records the snapshot itself and is deterministic too.
  const HomingTrialResult d = runHomingTrial(*arena_, *robot_, kPlace, start, HomingTrialOptions{}, 4);
  const HomingTrialResult e = runHomingTrial(*arena_, *robot_, kPlace, start, HomingTrialOptions{}, 4);
  EXPECT_EQ(d.final_pose.x, e.final_pose.x);
  EXPECT_TRUE(d.success) << d.message;
}

TEST_F(HomingTrialTest, StreamingSnapshotsAt10HzAlsoHome) {
  HomingTrialOptions options;
  options.render_on_demand = false;
  const HomingTrialRunner streaming(*arena_, *robot_, options);
  const HomingTarget target{kPlace, streaming.recordSnapshot(kPlace, 5)};
  const HomingTrialResult r = streaming.run(target, {-0.2, 0.05, 1.0}, 8);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_LT(r.final_error_m, 0.05);
  // Every 0.1 s of sim time.
  EXPECT_NEAR(r.snapshots_rendered, r.duration_s / 0.1, 1.0);
}

TEST_F(HomingTrialTest, TargetAcrossTheArenaFailsCleanly) {
  // A snapshot from the other side of the arena: far outside its catchment area. The trial must end
  // by itself with a reason, in bounded time, without touching anything.
  const Pose2 home{-1.2, -0.5, 0.0};
  const HomingTarget target{home, runner_->recordSnapshot(home, 3)};
  const HomingTrialResult r = runner_->run(target, {1.2, 0.5, 1.0}, 9);
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.timed_out);
  EXPECT_TRUE(r.reason == HomingFailure::kTooManyIterations || r.reason == HomingFailure::kRepeatedAvoidance)
      << toString(r.reason);
  EXPECT_FALSE(r.message.empty());
  EXPECT_GT(r.final_error_m, 1.0);
  EXPECT_LE(r.iterations, 40);
  // At most 40 iterations of: settle 0.2 s + snapshot ≤ 0.15 s + a turn ≤ π/1.5 rad/s + a 5 cm drive
  // at 4 cm/s, plus ≤ 3 avoidance episodes of ≤ 3.9 s: ≈ 200 s.
  EXPECT_LT(r.duration_s, 40 * (0.35 + kPi / 1.5 + 0.05 / 0.04 + 0.5) + 3 * 3.9);
  EXPECT_FALSE(r.has_heading_offset);
}

TEST_F(HomingTrialTest, MetricVectorFirstThenVisualHoming) {
  // 55 cm away; the path integrator's estimate of the place is off by 6 cm (the Fig. 2 situation):
  // the metric vector brings the robot near, visual homing corrects the error.
  const HomingTarget target{kPlace, runner_->recordSnapshot(kPlace, 5)};
  const Pose2 start{0.45, 0.3, -2.0};
  const Eigen::Vector2d estimated_place(kPlace.x + 0.04, kPlace.y - 0.045);
  const HomingTrialResult r = runner_->run(target, start, 21, estimated_place);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_LT(r.final_error_m, 0.05);
  // Visual homing only has the remaining ≈ 6 cm to do.
  EXPECT_LE(r.iterations, 10);
}

TEST_F(HomingTrialTest, RefusesABlockedStartAndBadOptions) {
  const HomingTarget target{kPlace, runner_->recordSnapshot(kPlace, 5)};
  const Obstacle& o = arena_->obstacles.front();
  EXPECT_THROW(runner_->run(target, {o.center_m.x(), o.center_m.y(), 0.0}, 1), InvalidArgument);
  HomingTrialOptions bad;
  bad.control_rate_hz = 1000.0;  // faster than the physics
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = HomingTrialOptions{};
  bad.method = "nonsense";
  EXPECT_THROW(HomingTrialRunner(*arena_, *robot_, bad), InvalidArgument);
  bad = HomingTrialOptions{};
  bad.max_duration_s = 0.0;
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

TEST_F(HomingTrialTest, SafetyNetEndsATrialThatRunsTooLong) {
  HomingTrialOptions options;
  options.max_duration_s = 3.0;
  const HomingTrialRunner runner(*arena_, *robot_, options);
  const HomingTarget target{kPlace, runner.recordSnapshot(kPlace, 5)};
  const HomingTrialResult r = runner.run(target, {0.3, 0.3, 0.0}, 2);
  EXPECT_TRUE(r.timed_out);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.reason, HomingFailure::kCancelled);
  EXPECT_NEAR(r.duration_s, 3.0, 0.011);
}

}  // namespace
}  // namespace vgn
