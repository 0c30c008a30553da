#include "view_graph_nav/core/geometry.h"

#include <cmath>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

constexpr double kTol = 1e-12;

void expectPoseNear(const Pose2& a, const Pose2& b, double tol = kTol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(wrapAngle(a.theta - b.theta), 0.0, tol);
}

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_NEAR(wrapAngle(0.0), 0.0, kTol);
  EXPECT_NEAR(wrapAngle(kPi), kPi, kTol);          // +π stays
  EXPECT_NEAR(wrapAngle(-kPi), kPi, kTol);         // -π maps to +π
  EXPECT_NEAR(wrapAngle(3 * kPi), kPi, 1e-9);
  EXPECT_NEAR(wrapAngle(kTwoPi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(wrapAngle(-kTwoPi - 0.1), -0.1, 1e-12);
  EXPECT_NEAR(wrapAngle(1000.0), std::remainder(1000.0, kTwoPi), 1e-9);
  for (double a = -20.0; a < 20.0; a += 0.37) {
    const double w = wrapAngle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-12);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-12);
  }
}

TEST(Pose2, ComposeWithKnownValues) {
  const Pose2 a{1.0, 2.0, kPi / 2};
  const Pose2 b{1.0, 0.0, kPi / 2};
  // b's x axis in a's frame points along world +y.
  expectPoseNear(compose(a, b), {1.0, 3.0, kPi});
}

TEST(Pose2, InverseAndBetween) {
  const Pose2 a{0.3, -1.2, 2.5};
  const Pose2 b{-0.7, 0.4, -1.9};
  expectPoseNear(compose(a, inverse(a)), {0, 0, 0});
  expectPoseNear(compose(inverse(a), a), {0, 0, 0});
  expectPoseNear(compose(a, between(a, b)), b);
  // Associativity.
  const Pose2 c{0.1, 0.2, 0.3};
  expectPoseNear(compose(compose(a, b), c), compose(a, compose(b, c)), 1e-12);
}

TEST(Pose2, TransformPointMatchesCompose) {
  const Pose2 frame{0.5, -0.25, 0.8};
  const Eigen::Vector2d p(0.3, 0.7);
  const Pose2 composed = compose(frame, {p.x(), p.y(), 0.0});
  const Eigen::Vector2d q = transformPoint(frame, p);
  EXPECT_NEAR(q.x(), composed.x, kTol);
  EXPECT_NEAR(q.y(), composed.y, kTol);
}

TEST(ApplyMotion, Eq3CorrectedAddsTheTurnOnce) {
  // Eq. 3 as printed would give θ' = 2θ + ρ; the correction is θ' = θ + ρ.
  const Pose2 start{1.0, 1.0, 0.5};
  const Pose2 end = applyMotion(start, {0.25, 2.0});
  EXPECT_NEAR(end.theta, 0.75, kTol);
  EXPECT_NEAR(end.x, 1.0 + 2.0 * std::cos(0.75), kTol);
  EXPECT_NEAR(end.y, 1.0 + 2.0 * std::sin(0.75), kTol);
}

TEST(ApplyMotion, EqualsComposeOfTurnThenStraight) {
  const Pose2 start{-0.4, 0.9, -2.8};
  const PolarMotion m{1.1, 0.35};
  const Pose2 expected = compose(compose(start, {0, 0, m.turn_rad}), {m.distance_m, 0, 0});
  expectPoseNear(applyMotion(start, m), expected, 1e-12);
}

TEST(ApplyMotion, PureTurnAndWrap) {
  const Pose2 end = applyMotion({0, 0, 3.0}, {0.5, 0.0});
  EXPECT_NEAR(end.x, 0.0, kTol);
  EXPECT_NEAR(end.theta, 3.5 - kTwoPi, kTol);
}

TEST(Rotation, IsOrthonormalCounterClockwise) {
  const Eigen::Matrix2d r = rotation(kPi / 2);
  const Eigen::Vector2d v = r * Eigen::Vector2d(1, 0);
  EXPECT_NEAR(v.x(), 0.0, kTol);
  EXPECT_NEAR(v.y(), 1.0, kTol);  // REP-103: counter-clockwise positive
  EXPECT_NEAR((r * r.transpose() - Eigen::Matrix2d::Identity()).norm(), 0.0, kTol);
}

TEST(DiscUnionArea, OneDiscTwoOverlappingAndNone) {
  EXPECT_EQ(discUnionArea_m2({}, 0.25, 0.01), 0.0);
  const double disc = kPi * 0.25 * 0.25;
  EXPECT_NEAR(discUnionArea_m2({{0.3, -0.2}}, 0.25, 0.005), disc, 0.01 * disc);
  // Two discs one radius apart: 2πr² minus the lens r²(2π/3 − √3/2); the repeated centre adds nothing.
  const double r = 0.25;
  const double expected = r * r * (4.0 * kPi / 3.0 + std::sqrt(3.0) / 2.0);
  EXPECT_NEAR(discUnionArea_m2({{0.0, 0.0}, {r, 0.0}, {0.0, 0.0}}, r, 0.005), expected, 0.01 * expected);
}

TEST(DiscUnionArea, RefusesInvalidSizes) {
  EXPECT_THROW(discUnionArea_m2({{0.0, 0.0}}, 0.25, 0.0), InvalidArgument);
  EXPECT_THROW(discUnionArea_m2({{0.0, 0.0}}, -1.0, 0.01), InvalidArgument);
  EXPECT_THROW(discUnionArea_m2({{std::nan(""), 0.0}}, 0.25, 0.01), InvalidArgument);
}

}  // namespace
}  // namespace vgn
