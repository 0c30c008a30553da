#include "view_graph_nav/motion/diff_drive.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(DiffDriveGeometry, DefaultsAreValid) { EXPECT_NO_THROW(DiffDriveGeometry().validate()); }

TEST(DiffDriveGeometry, RejectsNonPositiveOrNonFiniteFields) {
  const auto expectThrowNaming = [](const DiffDriveGeometry& geometry, const std::string& field) {
    try {
      geometry.validate();
      FAIL() << "no exception for " << field;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  DiffDriveGeometry g;
  g.wheel_base_m = 0.0;
  expectThrowNaming(g, "wheel_base_m");
  g = {};
  g.wheel_radius_m = -0.008;
  expectThrowNaming(g, "wheel_radius_m");
  g = {};
  g.ticks_per_m = kNaN;
  expectThrowNaming(g, "ticks_per_m");
  g = {};
  g.max_wheel_speed_m_per_s = kInf;
  expectThrowNaming(g, "max_wheel_speed_m_per_s");
  g = {};
  g.body_radius_m = -1.0;
  expectThrowNaming(g, "body_radius_m");
  g = {};
  g.max_wheel_accel_m_per_s2 = 0.0;
  expectThrowNaming(g, "max_wheel_accel_m_per_s2");
}

TEST(WheelSpeedsFromTwist, StraightAndTurnInPlace) {
  const DiffDriveGeometry g;
  WheelSpeeds s = wheelSpeedsFromTwist(0.04, 0.0, g);
  EXPECT_DOUBLE_EQ(s.left_m_per_s, 0.04);
  EXPECT_DOUBLE_EQ(s.right_m_per_s, 0.04);
  // ω = 1 rad/s in place: the wheels move ±b/2 per second, the right one forward (counter-clockwise).
  s = wheelSpeedsFromTwist(0.0, 1.0, g);
  EXPECT_DOUBLE_EQ(s.left_m_per_s, -0.5 * g.wheel_base_m);
  EXPECT_DOUBLE_EQ(s.right_m_per_s, 0.5 * g.wheel_base_m);
}

TEST(WheelSpeedsFromTwist, BelowLimitIsUnscaledAndInvertsToTheTwist) {
  const DiffDriveGeometry g;
  const WheelSpeeds s = wheelSpeedsFromTwist(0.05, 0.8, g);
  EXPECT_NEAR(0.5 * (s.left_m_per_s + s.right_m_per_s), 0.05, 1e-15);
  EXPECT_NEAR((s.right_m_per_s - s.left_m_per_s) / g.wheel_base_m, 0.8, 1e-13);
}

TEST(WheelSpeedsFromTwist, SaturationKeepsCurvature) {
  const DiffDriveGeometry g;
  const double v = 0.3;      // twice the wheel limit
  const double omega = 2.0;  // curvature 6.67 1/m
  const WheelSpeeds s = wheelSpeedsFromTwist(v, omega, g);
  const double fastest = std::max(std::abs(s.left_m_per_s), std::abs(s.right_m_per_s));
  EXPECT_NEAR(fastest, g.max_wheel_speed_m_per_s, 1e-15);
  const double v_out = 0.5 * (s.left_m_per_s + s.right_m_per_s);
  const double omega_out = (s.right_m_per_s - s.left_m_per_s) / g.wheel_base_m;
  EXPECT_NEAR(omega_out / v_out, omega / v, 1e-12);
  EXPECT_LT(v_out, v);
  // The faster wheel is the right one (turning left) and sits exactly at the limit.
  EXPECT_NEAR(s.right_m_per_s, g.max_wheel_speed_m_per_s, 1e-15);

  // The reversed twist (the same circle driven backwards): the limit applies to |speed|, the wheels
  // are exactly the negated ones, the right wheel now the fastest backwards.
  const WheelSpeeds b = wheelSpeedsFromTwist(-v, -omega, g);
  EXPECT_NEAR(b.right_m_per_s, -g.max_wheel_speed_m_per_s, 1e-15);
  EXPECT_NEAR(b.left_m_per_s, -s.left_m_per_s, 1e-15);

  // Pure rotation beyond the limit stays a pure rotation.
  const WheelSpeeds r = wheelSpeedsFromTwist(0.0, 100.0, g);
  EXPECT_NEAR(r.left_m_per_s, -g.max_wheel_speed_m_per_s, 1e-15);
  EXPECT_NEAR(r.right_m_per_s, g.max_wheel_speed_m_per_s, 1e-15);
}

TEST(WheelSpeedsFromTwist, RejectsNonFiniteTwistAndBadGeometry) {
  const DiffDriveGeometry g;
  EXPECT_THROW(wheelSpeedsFromTwist(kNaN, 0.0, g), InvalidArgument);
  EXPECT_THROW(wheelSpeedsFromTwist(0.0, kInf, g), InvalidArgument);
  DiffDriveGeometry bad;
  bad.max_wheel_speed_m_per_s = 0.0;
  EXPECT_THROW(wheelSpeedsFromTwist(0.01, 0.0, bad), InvalidArgument);
}

TEST(BodyIncrement, FromWheelsAnalytic) {
  const BodyIncrement inc = bodyIncrementFromWheels(0.01, 0.03, 0.05);
  EXPECT_DOUBLE_EQ(inc.ds_m, 0.02);
  EXPECT_DOUBLE_EQ(inc.dtheta_rad, 0.4);
  const BodyIncrement spin = bodyIncrementFromWheels(-0.002, 0.002, 0.04);
  EXPECT_DOUBLE_EQ(spin.ds_m, 0.0);
  EXPECT_DOUBLE_EQ(spin.dtheta_rad, 0.1);
}

TEST(BodyIncrement, WheelRoundTrip) {
  const double base = 0.053;
  const double cases[][2] = {{0.0, 0.0}, {0.01, 0.01}, {-0.02, 0.013}, {0.004, -0.007}, {1.5, -2.5}};
  for (const auto& c : cases) {
    const BodyIncrement inc = bodyIncrementFromWheels(c[0], c[1], base);
    double left = kNaN;
    double right = kNaN;
    wheelsFromBodyIncrement(inc, base, &left, &right);
    EXPECT_NEAR(left, c[0], 1e-15);
    EXPECT_NEAR(right, c[1], 1e-15);
    const BodyIncrement back = bodyIncrementFromWheels(left, right, base);
    EXPECT_NEAR(back.ds_m, inc.ds_m, 1e-15);
    EXPECT_NEAR(back.dtheta_rad, inc.dtheta_rad, 1e-13);
  }
}

TEST(BodyIncrement, RejectsBadArguments) {
  EXPECT_THROW(bodyIncrementFromWheels(0.01, 0.01, 0.0), InvalidArgument);
  EXPECT_THROW(bodyIncrementFromWheels(0.01, 0.01, -0.05), InvalidArgument);
  EXPECT_THROW(bodyIncrementFromWheels(kNaN, 0.01, 0.05), InvalidArgument);
  double left = 0.0;
  double right = 0.0;
  EXPECT_THROW(wheelsFromBodyIncrement({0.01, 0.0}, kNaN, &left, &right), InvalidArgument);
  EXPECT_THROW(wheelsFromBodyIncrement({0.01, 0.0}, 0.05, nullptr, &right), InvalidArgument);
  EXPECT_THROW(wheelsFromBodyIncrement({kInf, 0.0}, 0.05, &left, &right), InvalidArgument);
}

TEST(IntegrateArc, StraightLine) {
  const Pose2 start{1.0, 2.0, degToRad(30.0)};
  const Pose2 end = integrateArc(start, {0.5, 0.0});
  EXPECT_NEAR(end.x, 1.0 + 0.5 * std::cos(degToRad(30.0)), 1e-15);
  EXPECT_NEAR(end.y, 2.0 + 0.5 * std::sin(degToRad(30.0)), 1e-15);
  EXPECT_NEAR(end.theta, degToRad(30.0), 1e-15);
  // Backwards.
  const Pose2 back = integrateArc(start, {-0.5, 0.0});
  EXPECT_NEAR(back.x, 1.0 - 0.5 * std::cos(degToRad(30.0)), 1e-15);
  EXPECT_NEAR(back.y, 2.0 - 0.5 * std::sin(degToRad(30.0)), 1e-15);
}

TEST(IntegrateArc, TurnInPlace) {
  const Pose2 start{0.3, -0.2, 3.0};
  const Pose2 end = integrateArc(start, {0.0, 0.5});
  EXPECT_DOUBLE_EQ(end.x, 0.3);
  EXPECT_DOUBLE_EQ(end.y, -0.2);
  EXPECT_NEAR(end.theta, wrapAngle(3.5), 1e-15);  // wrapped past π
  EXPECT_LT(end.theta, 0.0);
}

TEST(IntegrateArc, QuarterCircleEndsAtTheRightPoint) {
  // Radius R, counter-clockwise quarter circle from the origin heading +x: centre (0, R), end (R, R).
  const double R = 0.2;
  const Pose2 end = integrateArc({0.0, 0.0, 0.0}, {0.5 * kPi * R, 0.5 * kPi});
  EXPECT_NEAR(end.x, R, 1e-15);
  EXPECT_NEAR(end.y, R, 1e-15);
  EXPECT_NEAR(end.theta, 0.5 * kPi, 1e-15);
  // Clockwise, from (1, 1) heading +y: centre (1 + R, 1), end (1 + R, 1 + R) heading 0.
  const Pose2 cw = integrateArc({1.0, 1.0, 0.5 * kPi}, {0.5 * kPi * R, -0.5 * kPi});
  EXPECT_NEAR(cw.x, 1.0 + R, 1e-15);
  EXPECT_NEAR(cw.y, 1.0 + R, 1e-15);
  EXPECT_NEAR(cw.theta, 0.0, 1e-15);
}

TEST(IntegrateArc, ManySmallStepsEqualOneArc) {
  // Exact integration composes: a circle of 2π split in 1000 steps returns to the start, and a
  // half circle in 17 steps equals the half circle in one.
  const double R = 0.1;
  Pose2 p{0.5, 0.5, 1.0};
  for (int i = 0; i < 1000; ++i) p = integrateArc(p, {kTwoPi * R / 1000.0, kTwoPi / 1000.0});
  EXPECT_NEAR(p.x, 0.5, 1e-13);
  EXPECT_NEAR(p.y, 0.5, 1e-13);
  EXPECT_NEAR(wrapAngle(p.theta - 1.0), 0.0, 1e-12);

  Pose2 q{0.0, 0.0, 0.0};
  for (int i = 0; i < 17; ++i) q = integrateArc(q, {kPi * R / 17.0, kPi / 17.0});
  const Pose2 one = integrateArc({0.0, 0.0, 0.0}, {kPi * R, kPi});
  EXPECT_NEAR(q.x, one.x, 1e-15);
  EXPECT_NEAR(q.y, one.y, 1e-15);
  EXPECT_NEAR(one.x, 0.0, 1e-15);
  EXPECT_NEAR(one.y, 2.0 * R, 1e-15);
}

TEST(IntegrateArc, MatchesCentreOfRotationFormula) {
  // x' = x + (ds/dθ)(sin(θ+dθ) − sin θ), y' = y − (ds/dθ)(cos(θ+dθ) − cos θ), for moderate dθ.
  const Pose2 start{0.1, 0.2, -2.0};
  for (double dtheta : {-1.0, -0.1, 0.01, 0.3, 2.5}) {
    const double ds = 0.07;
    const Pose2 end = integrateArc(start, {ds, dtheta});
    const double r = ds / dtheta;
    EXPECT_NEAR(end.x, start.x + r * (std::sin(start.theta + dtheta) - std::sin(start.theta)), 1e-14);
    EXPECT_NEAR(end.y, start.y - r * (std::cos(start.theta + dtheta) - std::cos(start.theta)), 1e-14);
  }
}

TEST(IntegrateArc, ContinuousAsTurnGoesToZero) {
  // The chord is ds·sinc(dθ/2): with the first-order deviation from the straight line being the
  // sideways offset ds·dθ/2, the end point must move smoothly through dθ = 0, including across the
  // switch between the series and the closed form (at |dθ/2| = 1e-3).
  const Pose2 start{0.0, 0.0, 0.7};
  const double ds = 0.05;
  const Pose2 straight = integrateArc(start, {ds, 0.0});
  for (double dtheta : {1e-15, -1e-12, 1e-9, -1e-6, 1e-4, 1.999e-3, 2.0e-3, 2.001e-3, -2.0e-3}) {
    const Pose2 end = integrateArc(start, {ds, dtheta});
    // Second order in dθ: offset ds·dθ/2 sideways, plus an along-track shortening of O(ds·dθ²).
    const double expected_x = straight.x - std::sin(start.theta) * ds * dtheta / 2.0;
    const double expected_y = straight.y + std::cos(start.theta) * ds * dtheta / 2.0;
    const double tolerance = ds * dtheta * dtheta + 1e-17;
    EXPECT_NEAR(end.x, expected_x, tolerance) << dtheta;
    EXPECT_NEAR(end.y, expected_y, tolerance) << dtheta;
  }
  // No jump across the series/closed-form switch: neighbours differ by ~ds·Δ(dθ)/2 only.
  const double h = 1e-12;
  const Pose2 below = integrateArc(start, {ds, 2e-3 - h});
  const Pose2 above = integrateArc(start, {ds, 2e-3 + h});
  EXPECT_NEAR(std::hypot(above.x - below.x, above.y - below.y), ds * h, 1e-16);
}

TEST(IntegrateArc, RejectsNonFiniteInput) {
  EXPECT_THROW(integrateArc({0.0, 0.0, 0.0}, {kNaN, 0.0}), InvalidArgument);
  EXPECT_THROW(integrateArc({0.0, 0.0, 0.0}, {0.0, kInf}), InvalidArgument);
  EXPECT_THROW(integrateArc({kNaN, 0.0, 0.0}, {0.01, 0.0}), InvalidArgument);
}

}  // namespace
}  // namespace vgn
