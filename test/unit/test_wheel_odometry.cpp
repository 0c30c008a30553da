#include "view_graph_nav/motion/wheel_odometry.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vgn {
namespace {

DiffDriveGeometry geometry() { return DiffDriveGeometry{}; }

TEST(WheelOdometry, StraightTicksGiveStraightMotion) {
  WheelOdometry odo(geometry(), PathIntegratorOptions{});
  std::string why;
  // 0.5 m in 100 readings of 60 ticks per wheel (12000 ticks/m → 5 mm each) over 0.02 s.
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(odo.addTicks(60, 60, 0.02, &why)) << why;
  EXPECT_NEAR(odo.pose().x, 0.5, 1e-12);
  EXPECT_NEAR(odo.pose().y, 0.0, 1e-12);
  EXPECT_NEAR(odo.pose().theta, 0.0, 1e-12);
  EXPECT_NEAR(odo.linearVelocity_m_per_s(), 0.25, 1e-12);
  EXPECT_NEAR(odo.angularVelocity_rad_per_s(), 0.0, 1e-12);
  // Along-track variance grows, and more than the cross-track one does not on a straight line: both positive.
  EXPECT_GT(odo.covariance()(0, 0), 0.0);
  EXPECT_GT(odo.covariance()(1, 1), 0.0);
  EXPECT_GT(odo.twistCovariance()(0, 0), 0.0);
}

TEST(WheelOdometry, TurnInPlace) {
  const DiffDriveGeometry g = geometry();
  WheelOdometry odo(g, PathIntegratorOptions{});
  std::string why;
  // Rotate by π/2: each wheel rolls b·π/4 in opposite directions.
  const double wheel_m = g.wheel_base_m * kPi / 4;
  const long ticks = std::lround(wheel_m * g.ticks_per_m);
  ASSERT_TRUE(odo.addTicks(-ticks, ticks, 1.0, &why)) << why;
  EXPECT_NEAR(odo.pose().theta, kPi / 2, 2.0 / g.ticks_per_m / g.wheel_base_m);
  EXPECT_NEAR(odo.pose().position().norm(), 0.0, 1e-12);
}

TEST(WheelOdometry, ImplausibleReadingIsRefusedAndStateUnchanged) {
  WheelOdometry odo(geometry(), PathIntegratorOptions{}, 1.0);
  std::string why;
  ASSERT_TRUE(odo.addTicks(60, 60, 0.02, &why));
  const Pose2 before = odo.pose();
  const Eigen::Matrix3d cov_before = odo.covariance();
  // 1e6 ticks in 20 ms is 83 m of travel: a corrupt reading.
  EXPECT_FALSE(odo.addTicks(1000000, 0, 0.02, &why));
  EXPECT_NE(why.find("implausible"), std::string::npos);
  EXPECT_FALSE(odo.addTicks(1, 1, 0.0, &why));
  EXPECT_NE(why.find("time step"), std::string::npos);
  EXPECT_EQ(odo.pose().x, before.x);
  EXPECT_EQ((odo.covariance() - cov_before).norm(), 0.0);
}

TEST(WheelOdometry, ResetReturnsToOrigin) {
  WheelOdometry odo(geometry(), PathIntegratorOptions{});
  std::string why;
  ASSERT_TRUE(odo.addTicks(100, 80, 0.02, &why));
  odo.reset();
  EXPECT_EQ(odo.pose().x, 0.0);
  EXPECT_EQ(odo.covariance().norm(), 0.0);
}

}  // namespace
}  // namespace vgn
