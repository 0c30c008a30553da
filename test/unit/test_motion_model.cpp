#include "view_graph_nav/motion/motion_model.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

OdometryMotionModel notesModel() {  // notes §2: α1 = α3 = 0.01, α2 = 0.05, α4 = 1e-4
  OdometryMotionModel m;
  m.alpha1 = 0.01;
  m.alpha2 = 0.05;
  m.alpha3 = 0.01;
  m.alpha4 = 1e-4;
  return m;
}

OdometryMotionModel zeroModel() {
  OdometryMotionModel m;
  m.alpha1 = m.alpha2 = m.alpha3 = m.alpha4 = 0.0;
  return m;
}

Eigen::Vector3d poseDifference(const Pose2& a, const Pose2& b) {
  return {a.x - b.x, a.y - b.y, wrapAngle(a.theta - b.theta)};
}

TEST(OdometryMotionModel, ValidateNamesTheOffendingAlpha) {
  EXPECT_NO_THROW(OdometryMotionModel().validate());
  EXPECT_NO_THROW(zeroModel().validate());
  for (int i = 1; i <= 4; ++i) {
    for (double bad : {-1e-6, kNaN, std::numeric_limits<double>::infinity()}) {
      OdometryMotionModel m;
      double* alphas[] = {&m.alpha1, &m.alpha2, &m.alpha3, &m.alpha4};
      *alphas[i - 1] = bad;
      try {
        m.validate();
        FAIL() << "alpha" << i << " = " << bad << " accepted";
      } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("alpha" + std::to_string(i)), std::string::npos) << e.what();
      }
    }
  }
}

TEST(OdometryIncrement, BetweenAnalytic) {
  // From (1, 1, 90°) to (1, 2, 0°): the translation points along the heading, then a right turn.
  const OdometryIncrement inc = OdometryIncrement::between({1.0, 1.0, 0.5 * kPi}, {1.0, 2.0, 0.0});
  EXPECT_NEAR(inc.rot1_rad, 0.0, 1e-15);
  EXPECT_NEAR(inc.trans_m, 1.0, 1e-15);
  EXPECT_NEAR(inc.rot2_rad, -0.5 * kPi, 1e-15);
  // Sideways to the left: rot1 = +90°, rot2 = −90° to keep the heading.
  const OdometryIncrement side = OdometryIncrement::between({0.0, 0.0, 0.0}, {0.0, 0.3, 0.0});
  EXPECT_NEAR(side.rot1_rad, 0.5 * kPi, 1e-15);
  EXPECT_NEAR(side.trans_m, 0.3, 1e-15);
  EXPECT_NEAR(side.rot2_rad, -0.5 * kPi, 1e-15);
}

TEST(OdometryIncrement, BetweenWrapsAngles) {
  // Heading 170° to −170° is a +20° turn, not −340°.
  const OdometryIncrement inc =
      OdometryIncrement::between({0.0, 0.0, degToRad(170.0)}, {0.0, 0.0, degToRad(-170.0)});
  EXPECT_NEAR(inc.rot1_rad, 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(inc.trans_m, 0.0);
  EXPECT_NEAR(inc.rot2_rad, degToRad(20.0), 1e-14);
  // A step backwards from heading 179°: rot1 is wrapped into (−π, π].
  const Pose2 from{0.0, 0.0, degToRad(179.0)};
  const OdometryIncrement back = OdometryIncrement::between(from, {0.1, 0.0, degToRad(179.0)});
  EXPECT_NEAR(back.rot1_rad, degToRad(-179.0), 1e-14);
  EXPECT_NEAR(back.rot2_rad, degToRad(179.0), 1e-14);
}

TEST(OdometryIncrement, BetweenZeroesRot1BelowMinTranslation) {
  const Pose2 from{0.0, 0.0, 0.0};
  const Pose2 to{0.0, 0.009, 0.3};  // 9 mm sideways: below the default 1 cm
  const OdometryIncrement inc = OdometryIncrement::between(from, to);
  EXPECT_DOUBLE_EQ(inc.rot1_rad, 0.0);
  EXPECT_NEAR(inc.trans_m, 0.009, 1e-15);
  EXPECT_NEAR(inc.rot2_rad, 0.3, 1e-15);
  const OdometryIncrement fine = OdometryIncrement::between(from, to, 1e-3);
  EXPECT_NEAR(fine.rot1_rad, 0.5 * kPi, 1e-15);
  EXPECT_NEAR(fine.rot2_rad, 0.3 - 0.5 * kPi, 1e-15);
  EXPECT_THROW(OdometryIncrement::between(from, to, -1.0), InvalidArgument);
  EXPECT_THROW(OdometryIncrement::between(from, {kNaN, 0.0, 0.0}), InvalidArgument);
}

TEST(OdometryIncrement, BetweenThenApplyRoundTrips) {
  Random rng(7);
  for (int i = 0; i < 200; ++i) {
    const Pose2 from{rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-kPi, kPi)};
    const Pose2 to{rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-kPi, kPi)};
    const OdometryIncrement inc = OdometryIncrement::between(from, to, 0.0);
    EXPECT_GE(inc.trans_m, 0.0);
    EXPECT_LE(std::abs(inc.rot1_rad), kPi);
    EXPECT_LE(std::abs(inc.rot2_rad), kPi);
    const Pose2 back = applyIncrement(from, inc);
    EXPECT_LT(poseDifference(back, to).norm(), 1e-13);
  }
}

TEST(OdometryIncrement, FromMotionMatchesTheMotionOperator) {
  const PolarMotion motion{degToRad(-40.0), 0.25};
  const OdometryIncrement inc = OdometryIncrement::fromMotion(motion);
  EXPECT_DOUBLE_EQ(inc.rot1_rad, motion.turn_rad);
  EXPECT_DOUBLE_EQ(inc.trans_m, motion.distance_m);
  EXPECT_DOUBLE_EQ(inc.rot2_rad, 0.0);
  const Pose2 start{0.4, -0.3, 2.9};
  EXPECT_LT(poseDifference(applyIncrement(start, inc), applyMotion(start, motion)).norm(), 1e-15);
  EXPECT_THROW(OdometryIncrement::fromMotion({kNaN, 0.1}), InvalidArgument);
}

TEST(ApplyIncrement, AnalyticAndWrapped) {
  const Pose2 p = applyIncrement({1.0, 0.0, 0.5 * kPi}, {0.5 * kPi, 2.0, 0.5 * kPi + 0.1});
  EXPECT_NEAR(p.x, -1.0, 1e-15);
  EXPECT_NEAR(p.y, 0.0, 1e-15);
  EXPECT_NEAR(p.theta, wrapAngle(1.5 * kPi + 0.1), 1e-15);
  EXPECT_GT(p.theta, -kPi);
  EXPECT_LE(p.theta, kPi);
}

TEST(IncrementVariances, AreTheNotesFormulas) {
  const OdometryMotionModel m = notesModel();
  const OdometryIncrement inc{0.3, 0.2, -0.5};
  const Eigen::Vector3d v = incrementVariances(inc, m);
  EXPECT_DOUBLE_EQ(v(0), 0.01 * 0.09 + 0.05 * 0.04);
  EXPECT_DOUBLE_EQ(v(1), 0.01 * 0.04 + 1e-4 * (0.09 + 0.25));
  EXPECT_DOUBLE_EQ(v(2), 0.01 * 0.25 + 0.05 * 0.04);
  EXPECT_EQ(incrementVariances({0.0, 0.0, 0.0}, m), Eigen::Vector3d::Zero());
}

TEST(SampleMotion, ZeroAlphasAreExact) {
  const OdometryMotionModel m = zeroModel();
  Random rng(11);
  Pose2 sampled{0.1, 0.2, -3.0};
  Pose2 exact = sampled;
  for (int i = 0; i < 50; ++i) {
    const OdometryIncrement inc{rng.uniform(-1, 1), rng.uniform(0, 0.3), rng.uniform(-1, 1)};
    sampled = sampleMotion(sampled, inc, m, rng);
    exact = applyIncrement(exact, inc);
    EXPECT_EQ(sampled.x, exact.x);
    EXPECT_EQ(sampled.y, exact.y);
    EXPECT_EQ(sampled.theta, exact.theta);
  }
}

TEST(SampleMotion, SameSeedSameSamples) {
  const OdometryMotionModel m = notesModel();
  Random a(99);
  Random b(99);
  for (int i = 0; i < 20; ++i) {
    const Pose2 pa = sampleMotion({0, 0, 0}, {0.2, 0.1, -0.1}, m, a);
    const Pose2 pb = sampleMotion({0, 0, 0}, {0.2, 0.1, -0.1}, m, b);
    EXPECT_EQ(pa.x, pb.x);
    EXPECT_EQ(pa.theta, pb.theta);
  }
}

TEST(SampleMotion, NoiseTermsAreVariancesNotStandardDeviations) {
  // Only α3 > 0, a 0.5 m step along x: x = δ̂t exactly, with Var(δ̂t) = α3·δt² = 0.0025 m². Reading
  // α3·δt² as a standard deviation (the amcl bug) gives 6.25e-6 m², and a linear law α3·δt gives
  // 0.005 m². The relative standard error of a sample variance of N = 2000 normals is √(2/(N−1)) ≈
  // 3.2 %, so ±15 % (≈ 4.7 standard errors) separates all three with a wide margin.
  OdometryMotionModel m = zeroModel();
  m.alpha3 = 0.01;
  const OdometryIncrement inc{0.0, 0.5, 0.0};
  Random rng(2024);
  const int n = 2000;
  double sum = 0.0;
  double sum_sq = 0.0;
  for (int i = 0; i < n; ++i) {
    const Pose2 p = sampleMotion({0.0, 0.0, 0.0}, inc, m, rng);
    EXPECT_EQ(p.y, 0.0);
    EXPECT_EQ(p.theta, 0.0);
    sum += p.x;
    sum_sq += p.x * p.x;
  }
  const double mean = sum / n;
  const double variance = (sum_sq - n * mean * mean) / (n - 1);
  EXPECT_NEAR(mean, 0.5, 4.0 * 0.05 / std::sqrt(n));
  EXPECT_NEAR(variance / 0.0025, 1.0, 0.15) << "variance " << variance;
}

TEST(MotionJacobians, MatchFiniteDifferences) {
  Random rng(5);
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const Pose2 pose{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-kPi, kPi)};
    const OdometryIncrement inc{rng.uniform(-kPi, kPi), rng.uniform(0.0, 0.5), rng.uniform(-kPi, kPi)};
    Eigen::Matrix3d G;
    Eigen::Matrix3d V;
    motionJacobians(pose, inc, &G, &V);
    Eigen::Matrix3d G_fd;
    Eigen::Matrix3d V_fd;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d dp = Eigen::Vector3d::Zero();
      dp(k) = h;
      const Pose2 plus = applyIncrement(Pose2::fromVector(pose.vector() + dp), inc);
      const Pose2 minus = applyIncrement(Pose2::fromVector(pose.vector() - dp), inc);
      G_fd.col(k) = poseDifference(plus, minus) / (2.0 * h);
      double du[3] = {0.0, 0.0, 0.0};
      du[k] = h;
      const OdometryIncrement up{inc.rot1_rad + du[0], inc.trans_m + du[1], inc.rot2_rad + du[2]};
      const OdometryIncrement down{inc.rot1_rad - du[0], inc.trans_m - du[1], inc.rot2_rad - du[2]};
      V_fd.col(k) = poseDifference(applyIncrement(pose, up), applyIncrement(pose, down)) / (2.0 * h);
    }
    EXPECT_LT((G - G_fd).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial << "\n" << G << "\n" << G_fd;
    EXPECT_LT((V - V_fd).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial << "\n" << V << "\n" << V_fd;
  }
  Eigen::Matrix3d G;
  EXPECT_THROW(motionJacobians({}, {}, &G, nullptr), InvalidArgument);
}

TEST(PropagateGaussian, SingleStraightStepAnalytic) {
  // θ = 0, (0, t, 0): V = [[0,1,0],[t,0,0],[1,0,1]], M = diag(α2t², α3t², α2t²), so
  // C' = [[α3t², 0, 0], [0, α2t⁴, α2t³], [0, α2t³, 2α2t²]].
  const OdometryMotionModel m = notesModel();
  const double t = 0.2;
  Pose2 mean{0.0, 0.0, 0.0};
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  const Eigen::Matrix3d G = propagateGaussian(&mean, &C, {0.0, t, 0.0}, m);
  Eigen::Matrix3d expected;
  expected << m.alpha3 * t * t, 0.0, 0.0,
              0.0, m.alpha2 * std::pow(t, 4), m.alpha2 * std::pow(t, 3),
              0.0, m.alpha2 * std::pow(t, 3), 2.0 * m.alpha2 * t * t;
  EXPECT_LT((C - expected).cwiseAbs().maxCoeff(), 1e-17);
  EXPECT_NEAR(mean.x, t, 1e-15);
  Eigen::Matrix3d expected_G = Eigen::Matrix3d::Identity();
  expected_G(1, 2) = t;
  EXPECT_LT((G - expected_G).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(PropagateGaussian, PriorIsCarriedThroughG) {
  // With zero alphas the covariance is only transported: C' = G C Gᵀ, and stays symmetric.
  Pose2 mean{0.3, 0.1, 1.0};
  Eigen::Matrix3d C;
  C << 0.02, 0.005, -0.001,
       0.005, 0.03, 0.002,
       -0.001, 0.002, 0.01;
  const Eigen::Matrix3d before = C;
  const Pose2 start = mean;
  const OdometryIncrement inc{0.4, 0.3, -0.2};
  const Eigen::Matrix3d G = propagateGaussian(&mean, &C, inc, zeroModel());
  EXPECT_LT((C - G * before * G.transpose()).cwiseAbs().maxCoeff(), 1e-16);
  EXPECT_EQ(C, C.transpose());
  EXPECT_LT(poseDifference(mean, applyIncrement(start, inc)).norm(), 1e-15);
  EXPECT_THROW(propagateGaussian(nullptr, &C, inc, zeroModel()), InvalidArgument);
  Eigen::Matrix3d bad = C;
  bad(1, 1) = kNaN;
  EXPECT_THROW(propagateGaussian(&mean, &bad, inc, zeroModel()), InvalidArgument);
}

TEST(PropagateGaussian, MatchesMonteCarloOfSampledPaths) {
  // The statistical test: 2000 paths sampled with sampleMotion (seeded) against the first-order
  // propagation of the same 10 increments (mixed turns, straights and a turn in place), alphas of the
  // notes. Bounds:
  //  - mean: 4 standard errors σ/√N per component. The first-order mean ignores the second-order bias
  //    E[cos ε] ≈ 1 − σ²/2; for this short path (steps ≤ 3 cm, turns ≤ 0.25 rad, the big turn last)
  //    a 10⁶-sample run gave a bias of ≤ 0.016 σ, i.e. ≤ 0.75 standard errors at N = 2000, so more
  //    than 3 standard errors of margin remain for the sampling noise.
  //  - variances: the sample variance of N normals has relative spread √(2/(N−1)) ≈ 3.2 % (chi-square);
  //    ±20 % is ≈ 6 of those, which leaves room for the heavier-than-normal tails of the nonlinear
  //    model (the 10⁶-sample run agreed with the propagation to 0.3 %).
  //  - covariances: a sample covariance has standard error √((σᵢ²σⱼ² + σᵢⱼ²)/N) for normal data; 6 of
  //    those for the same reason.
  const OdometryMotionModel m = notesModel();
  const std::vector<OdometryIncrement> path = {
      {0.0, 0.03, 0.0},  {0.2, 0.03, 0.0},    {0.0, 0.03, 0.1},  {-0.25, 0.03, 0.0}, {0.0, 0.03, 0.0},
      {0.1, 0.03, -0.15}, {0.0, 0.03, 0.0},  {-0.2, 0.02, 0.2}, {0.0, 0.03, 0.0},   {0.0, 0.0, 0.4}};
  const Pose2 start{0.2, -0.1, 0.3};
  Pose2 mean = start;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& inc : path) propagateGaussian(&mean, &C, inc, m);

  const int n = 2000;
  Random rng(20070101);
  std::vector<Eigen::Vector3d> deviations;
  deviations.reserve(n);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    Pose2 p = start;
    for (const auto& inc : path) p = sampleMotion(p, inc, m, rng);
    deviations.push_back(poseDifference(p, mean));
    sum += deviations.back();
  }
  const Eigen::Vector3d sample_mean = sum / n;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const auto& d : deviations) S += (d - sample_mean) * (d - sample_mean).transpose();
  S /= (n - 1);

  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(sample_mean(i)), 4.0 * std::sqrt(C(i, i) / n)) << "mean component " << i;
    EXPECT_NEAR(S(i, i) / C(i, i), 1.0, 0.2) << "variance component " << i;
    for (int j = i + 1; j < 3; ++j) {
      const double se = std::sqrt((C(i, i) * C(j, j) + C(i, j) * C(i, j)) / n);
      EXPECT_NEAR(S(i, j), C(i, j), 6.0 * se) << "covariance " << i << j;
    }
  }
  // The test is only meaningful if the path's noise is not negligible: heading σ of a few degrees.
  EXPECT_GT(std::sqrt(C(2, 2)), degToRad(2.0));
}

}  // namespace
}  // namespace vgn
