#include "view_graph_nav/experiments/spiral.h"

#include <cmath>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/motion/diff_drive.h"

namespace vgn {
namespace {

TEST(SpiralPath, RadiusGrowsByTheTurnSpacingPerTurn) {
  const SpiralPath spiral(0.1, 0.2, 0.7);
  EXPECT_NEAR(spiral.pointAtAngle(0.0).x(), 0.1, 1e-12);
  EXPECT_NEAR(spiral.pointAtAngle(kTwoPi).norm(), 0.3, 1e-12);
  EXPECT_NEAR(spiral.pointAtAngle(kPi / 2).y(), 0.15, 1e-12);  // counter-clockwise
  EXPECT_NEAR(spiral.points().back().norm(), 0.7, 1e-9);
  // Consecutive samples are at most the sample step apart, and the length is their sum.
  double sum = 0.0;
  for (std::size_t i = 1; i < spiral.points().size(); ++i) {
    const double d = (spiral.points()[i] - spiral.points()[i - 1]).norm();
    EXPECT_LE(d, 0.005 * 1.02);  // first-order step in φ: within 2 % of the nominal step
    if (i + 1 < spiral.points().size()) {  // the last step ends at max_radius
      EXPECT_GE(d, 0.005 * 0.98);
    }
    sum += d;
  }
  EXPECT_NEAR(sum, spiral.length_m(), 1e-9);
  // Closed form of the Archimedean spiral's length ≈ π (R² − r²) / spacing for many turns (within 1 %).
  EXPECT_NEAR(spiral.length_m(), kPi * (0.49 - 0.01) / 0.2, 0.01 * spiral.length_m());
}

TEST(SpiralPath, RefusesInvalidRadii) {
  EXPECT_THROW(SpiralPath(0.5, 0.2, 0.4), InvalidArgument);
  EXPECT_THROW(SpiralPath(0.0, 0.2, 0.4), InvalidArgument);
  EXPECT_THROW(SpiralPath(0.1, -0.2, 0.4), InvalidArgument);
}

// Drives an ideal unicycle with the pursuit commands and checks that it tracks the path.
TEST(PurePursuit, IdealRobotFollowsTheSpiralClosely) {
  const SpiralPath spiral(0.1, 0.2, 0.6);
  PurePursuit pursuit(spiral.points(), 0.06, 0.05);
  Pose2 pose;  // starts at the origin facing +x; the spiral starts at (0.1, 0)
  const double dt = 0.02;
  double max_deviation_after_start = 0.0;
  int steps = 0;
  while (!pursuit.done() && steps < 200000) {
    const Twist2 cmd = pursuit.command(pose);
    pose = integrateArc(pose, {cmd.v_m_per_s * dt, cmd.omega_rad_per_s * dt});
    if (pursuit.progress_m() > 0.3) {
      double best = 1e9;
      for (const auto& p : spiral.points()) best = std::min(best, (p - pose.position()).norm());
      max_deviation_after_start = std::max(max_deviation_after_start, best);
    }
    ++steps;
  }
  EXPECT_TRUE(pursuit.done());
  EXPECT_LT(max_deviation_after_start, 0.02);
  EXPECT_NEAR(pose.position().norm(), 0.6, 0.07);
  EXPECT_NEAR(pursuit.progress_m(), spiral.length_m(), 0.07);
  const Twist2 after = pursuit.command(pose);
  EXPECT_EQ(after.v_m_per_s, 0.0);
}

TEST(PurePursuit, TurnsInPlaceWhenTheGoalIsBehind) {
  PurePursuit pursuit({{0.0, 0.0}, {-0.5, 0.0}, {-1.0, 0.0}}, 0.1, 0.05);
  const Twist2 cmd = pursuit.command({0.0, 0.0, 0.0});
  EXPECT_EQ(cmd.v_m_per_s, 0.0);
  EXPECT_NE(cmd.omega_rad_per_s, 0.0);
  EXPECT_THROW(PurePursuit({{0, 0}}, 0.1, 0.05), InvalidArgument);
}

}  // namespace
}  // namespace vgn
