#include "view_graph_nav/motion/wheel_odometry.h"

#include <climits>
#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include "view_graph_nav/motion/encoder_stamps.h"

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

// The node's use of the gate: decide, integrate, and mark as used what was integrated.
EncoderStampVerdict feed(EncoderStampGate* gate, double stamp, double now) {
  const EncoderStampDecision d = gate->decide(stamp, now);
  if (d.verdict == EncoderStampVerdict::kUse || d.verdict == EncoderStampVerdict::kReset) gate->used(stamp);
  return d.verdict;
}

TEST(EncoderStampGate, DuplicateAndOutOfOrderReadingsAreDroppedNeverAReset) {
  EncoderStampGate gate;
  EXPECT_EQ(feed(&gate, 10.0, 10.0), EncoderStampVerdict::kUse);
  const EncoderStampDecision next = gate.decide(10.02, 10.02);
  EXPECT_EQ(next.verdict, EncoderStampVerdict::kUse);
  EXPECT_NEAR(next.check_step_s, 0.02, 1e-12);
  gate.used(10.02);
  EXPECT_EQ(feed(&gate, 10.02, 10.03), EncoderStampVerdict::kDropOld);  // duplicate
  EXPECT_EQ(feed(&gate, 9.0, 10.03), EncoderStampVerdict::kDropOld);    // out of order
  const EncoderStampDecision after = gate.decide(10.04, 10.04);
  EXPECT_EQ(after.verdict, EncoderStampVerdict::kUse);
  EXPECT_NEAR(after.check_step_s, 0.02, 1e-12);  // against the last used stamp
}

TEST(EncoderStampGate, OnlyAClockJumpBackwardsResetsOnce) {
  EncoderStampGate gate;
  EXPECT_EQ(feed(&gate, 50.0, 50.0), EncoderStampVerdict::kUse);
  EXPECT_EQ(feed(&gate, 0.5, 0.5), EncoderStampVerdict::kReset);  // the simulator restarted
  EXPECT_EQ(feed(&gate, 0.52, 0.52), EncoderStampVerdict::kUse);
  EXPECT_EQ(feed(&gate, 0.54, 0.54), EncoderStampVerdict::kUse);
}

TEST(EncoderStampGate, AFarFutureStampIsDroppedAndALaggingClockIsNot) {
  EncoderStampGate gate;
  EXPECT_EQ(feed(&gate, 10.0, 10.0), EncoderStampVerdict::kUse);
  EXPECT_EQ(feed(&gate, 10.0 + 1e6, 10.02), EncoderStampVerdict::kDropFuture);
  EXPECT_EQ(feed(&gate, 10.04, 10.04), EncoderStampVerdict::kUse);
  // /clock arrives on its own connection and may lag the readings by seconds under load.
  EXPECT_EQ(feed(&gate, 15.0, 10.05), EncoderStampVerdict::kUse);
  // Before the first /clock (now = 0) readings are used.
  EncoderStampGate fresh;
  EXPECT_EQ(feed(&fresh, 120.0, 0.0), EncoderStampVerdict::kUse);
}

TEST(EncoderStampGate, Int32MaxTicksOverALongGapAreRefusedAndDoNotMoveTheLastStamp) {
  // Even with a clock that really advanced 1e6 s, the increment is checked against max_gap_s.
  EncoderStampGate gate;
  WheelOdometry odo(geometry(), PathIntegratorOptions{});
  std::string why;
  ASSERT_EQ(feed(&gate, 10.0, 10.0), EncoderStampVerdict::kUse);
  const EncoderStampDecision d = gate.decide(40.0, 40.0);
  ASSERT_EQ(d.verdict, EncoderStampVerdict::kUse);
  EXPECT_DOUBLE_EQ(d.check_step_s, EncoderStampOptions{}.max_gap_s);
  EXPECT_FALSE(odo.addTicks(INT_MAX, INT_MAX, d.check_step_s, &why));  // refused: not used
  EXPECT_FALSE(why.empty());
  EXPECT_EQ(odo.pose().x, 0.0);
  EXPECT_EQ(gate.decide(10.02, 40.0).verdict, EncoderStampVerdict::kUse);  // still measured from 10.0
}

TEST(EncoderStampGate, SeededFuzzNeverAcceptsAStampBeforeTheLastUsedOne) {
  EncoderStampGate gate;
  std::uint64_t state = 7;
  auto next = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / static_cast<double>(1ULL << 53);
  };
  double clock = 0.0, last_used = -1.0;
  int resets = 0;
  for (int i = 0; i < 20000; ++i) {
    clock += 0.02;
    const double stamp = clock + (next() - 0.7) * 0.2;  // jittered, often out of order
    const EncoderStampDecision d = gate.decide(stamp, clock);
    if (d.verdict == EncoderStampVerdict::kUse) {
      EXPECT_GT(stamp, last_used);
      EXPECT_GT(d.check_step_s, 0.0);
      EXPECT_LE(d.check_step_s, EncoderStampOptions{}.max_gap_s);
      if (next() < 0.9) {  // most readings are plausible and integrated
        gate.used(stamp);
        last_used = stamp;
      }
    }
    resets += d.verdict == EncoderStampVerdict::kReset ? 1 : 0;
  }
  EXPECT_EQ(resets, 0);  // the clock never went back
}

}  // namespace
}  // namespace vgn
