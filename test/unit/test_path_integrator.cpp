#include "view_graph_nav/motion/path_integrator.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

PathIntegratorOptions notesOptions() {  // notes §2 alphas, the default 5 cm / 0.35 rad segments
  PathIntegratorOptions o;
  o.model.alpha1 = 0.01;
  o.model.alpha2 = 0.05;
  o.model.alpha3 = 0.01;
  o.model.alpha4 = 1e-4;
  o.segment_length_m = 0.05;
  o.segment_angle_rad = 0.35;
  return o;
}

Eigen::Vector3d poseDifference(const Pose2& a, const Pose2& b) {
  return {a.x - b.x, a.y - b.y, wrapAngle(a.theta - b.theta)};
}

double maxRelativeDifference(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

// Feeds an arc of length `length` turning by `turn` as `steps` equal increments.
void driveArc(PathIntegrator* integrator, double length, double turn, int steps) {
  for (int i = 0; i < steps; ++i) integrator->addIncrement({length / steps, turn / steps});
}

TEST(PathIntegratorOptions, ValidateNamesTheOffendingField) {
  EXPECT_NO_THROW(PathIntegratorOptions().validate());
  const auto expectThrowNaming = [](const PathIntegratorOptions& o, const std::string& field) {
    try {
      o.validate();
      FAIL() << "accepted bad " << field;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
    EXPECT_THROW(PathIntegrator integrator(o), InvalidArgument);
  };
  PathIntegratorOptions o;
  o.segment_length_m = 0.0;
  expectThrowNaming(o, "segment_length_m");
  o = {};
  o.segment_length_m = kNaN;
  expectThrowNaming(o, "segment_length_m");
  o = {};
  o.segment_angle_rad = -0.1;
  expectThrowNaming(o, "segment_angle_rad");
  o = {};
  o.segment_angle_rad = 4.0;  // more than π: a segment's net turn would alias
  expectThrowNaming(o, "segment_angle_rad");
  o = {};
  o.model.alpha2 = -1.0;
  expectThrowNaming(o, "alpha2");
}

TEST(PathIntegrator, StartsAtTheResetState) {
  PathIntegrator integrator(notesOptions());
  EXPECT_EQ(integrator.pose().vector(), Eigen::Vector3d::Zero());
  EXPECT_EQ(integrator.covariance(), Eigen::Matrix3d::Zero());
  EXPECT_EQ(integrator.transitionSinceMark(), Eigen::Matrix3d::Identity());
  EXPECT_EQ(integrator.distanceTravelled_m(), 0.0);

  Eigen::Matrix3d C = Eigen::Matrix3d::Identity() * 0.01;
  C(0, 1) = C(1, 0) = 0.002;
  integrator.reset({1.0, 2.0, 7.0}, C);
  EXPECT_EQ(integrator.pose().x, 1.0);
  EXPECT_NEAR(integrator.pose().theta, wrapAngle(7.0), 1e-15);  // kept wrapped
  EXPECT_LT((integrator.covariance() - C).cwiseAbs().maxCoeff(), 1e-18);
}

TEST(PathIntegrator, MeanEqualsDirectComposition) {
  PathIntegrator integrator(notesOptions());
  const Pose2 start{0.5, -0.25, 2.5};
  integrator.reset(start);
  Random rng(3);
  Pose2 composed = start;
  double length = 0.0;
  for (int i = 0; i < 500; ++i) {
    const BodyIncrement inc{rng.uniform(-0.002, 0.006), rng.uniform(-0.05, 0.08)};
    integrator.addIncrement(inc);
    // The same motion as an SE(2) composition of the increment's own relative arc.
    composed = compose(composed, integrateArc({}, inc));
    length += std::abs(inc.ds_m);
  }
  EXPECT_LT(poseDifference(integrator.pose(), composed).norm(), 1e-12);
  EXPECT_NEAR(integrator.distanceTravelled_m(), length, 1e-12);

  // A full circle in 1000 steps comes back to where it started.
  integrator.reset(start);
  driveArc(&integrator, kTwoPi * 0.1, kTwoPi, 1000);
  EXPECT_LT(poseDifference(integrator.pose(), start).norm(), 1e-12);
  EXPECT_NEAR(integrator.distanceTravelled_m(), kTwoPi * 0.1, 1e-12);
}

TEST(PathIntegrator, ZeroAlphasGiveZeroCovariance) {
  PathIntegratorOptions o;
  o.model.alpha1 = o.model.alpha2 = o.model.alpha3 = o.model.alpha4 = 0.0;
  PathIntegrator integrator(o);
  driveArc(&integrator, 0.73, 1.9, 300);
  driveArc(&integrator, 0.0, -2.0, 50);
  EXPECT_EQ(integrator.covariance(), Eigen::Matrix3d::Zero());
  EXPECT_NE(integrator.transitionSinceMark(), Eigen::Matrix3d::Identity());
}

// Closed form for n whole straight segments of length L along heading 0 (first order, notes §2):
// segment k adds rotation noises e1, e2 of variance σ² = α2·L² and along-track noise of variance α3·L²;
// y_n = L·Σ_k [(n−k+1)·e1_k + (n−k)·e2_k], θ_n = Σ_k (e1_k + e2_k), x_n = Σ_k (along-track noise).
Eigen::Matrix3d straightSegmentsCovariance(int n, double L, const OdometryMotionModel& m) {
  const double sigma2 = m.alpha2 * L * L;
  const double sum_squares = n * (n + 1.0) * (2.0 * n + 1.0) / 6.0 + (n - 1.0) * n * (2.0 * n - 1.0) / 6.0;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  C(0, 0) = n * m.alpha3 * L * L;
  C(1, 1) = L * L * sigma2 * sum_squares;
  C(1, 2) = C(2, 1) = L * sigma2 * n * n;
  C(2, 2) = 2.0 * n * sigma2;
  return C;
}

TEST(PathIntegrator, StraightWholeSegmentsMatchClosedForm) {
  const PathIntegratorOptions o = notesOptions();
  const int n = 8;
  const double L = o.segment_length_m;
  PathIntegrator integrator(o);
  driveArc(&integrator, n * L, 0.0, n * 10);  // 10 increments per segment
  const Eigen::Matrix3d expected = straightSegmentsCovariance(n, L, o.model);
  EXPECT_LT(maxRelativeDifference(integrator.covariance(), expected), 1e-12)
      << integrator.covariance() << "\n" << expected;
  EXPECT_NEAR(integrator.covariance()(0, 0), n * o.model.alpha3 * L * L, 1e-18);

  // The same along a heading of 1 rad: the covariance is the rotated one, with along-track variance
  // n·α3·L² in the direction of travel.
  const double phi = 1.0;
  integrator.reset({0.3, 0.4, phi});
  driveArc(&integrator, n * L, 0.0, n * 10);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  R.topLeftCorner<2, 2>() = rotation(phi);
  const Eigen::Matrix3d rotated = R * expected * R.transpose();
  EXPECT_LT(maxRelativeDifference(integrator.covariance(), rotated), 1e-12);
  const Eigen::Vector2d along(std::cos(phi), std::sin(phi));
  EXPECT_NEAR(along.dot(integrator.covariance().topLeftCorner<2, 2>() * along), n * o.model.alpha3 * L * L,
              1e-15);
}

TEST(PathIntegrator, OpenSegmentIsPropagatedAndClosingDoesNotJump) {
  const PathIntegratorOptions o = notesOptions();
  PathIntegrator integrator(o);
  driveArc(&integrator, 0.025, 0.0, 5);  // half a segment, still open
  EXPECT_NEAR(integrator.covariance()(0, 0), o.model.alpha3 * 0.025 * 0.025, 1e-18);
  driveArc(&integrator, 0.012, 0.15, 4);
  const Eigen::Matrix3d before = integrator.covariance();
  integrator.mark();  // closes the open segment: the covariance must stay what it was
  EXPECT_LT(maxRelativeDifference(integrator.covariance(), before), 1e-12);
  EXPECT_EQ(integrator.transitionSinceMark(), Eigen::Matrix3d::Identity());
  integrator.mark();  // nothing travelled since: a no-op
  EXPECT_LT(maxRelativeDifference(integrator.covariance(), before), 1e-12);
}

TEST(PathIntegrator, OpenArcSegmentGrowsSmoothly) {
  // A tight open arc (2 cm turning 0.3 rad, below both segment limits): its decomposition is
  // δr1 = δr2 = Δθ/2 along the chord, so the heading variance grows steadily to α1·Δθ²/2 + 2·α2·chord².
  // Had δr1 been zeroed below 1 cm (the notes' threshold for whole steps), the heading variance would
  // fall by almost half as the chord passed 1 cm.
  const PathIntegratorOptions o = notesOptions();
  PathIntegrator integrator(o);
  double previous = 0.0;
  for (int i = 0; i < 100; ++i) {
    integrator.addIncrement({0.02 / 100, 0.3 / 100});
    const double heading_variance = integrator.covariance()(2, 2);
    EXPECT_GE(heading_variance, previous) << "step " << i;
    previous = heading_variance;
  }
  const double chord = 2.0 * (0.02 / 0.3) * std::sin(0.15);
  EXPECT_NEAR(previous, o.model.alpha1 * 0.3 * 0.3 / 2.0 + 2.0 * o.model.alpha2 * chord * chord, 1e-15);
}

TEST(PathIntegrator, CovarianceIsIndependentOfTheIncrementRate) {
  const PathIntegratorOptions o = notesOptions();
  const auto run = [&o](double length, double turn, int steps) {
    PathIntegrator integrator(o);
    driveArc(&integrator, length, turn, steps);
    return integrator.covariance();
  };
  // 1 m straight as 100 or 10000 increments: the same 20 segments.
  const Eigen::Matrix3d coarse = run(1.0, 0.0, 100);
  const Eigen::Matrix3d fine = run(1.0, 0.0, 10000);
  EXPECT_LT(maxRelativeDifference(fine, coarse), 0.02) << coarse << "\n" << fine;
  EXPECT_NEAR(coarse(0, 0), 20 * o.model.alpha3 * 0.05 * 0.05, 1e-15);
  // A rate that does not divide the segment (137 steps: 7-step segments of 5.1 cm and a short open
  // one) and a curved path (a quarter circle of 1 m): within a few per cent.
  EXPECT_LT(maxRelativeDifference(run(1.0, 0.0, 137), coarse), 0.05);
  const Eigen::Matrix3d arc = run(1.0, 0.5 * kPi, 100);
  EXPECT_LT(maxRelativeDifference(run(1.0, 0.5 * kPi, 10000), arc), 0.02);
  EXPECT_LT(maxRelativeDifference(run(1.0, 0.5 * kPi, 1000), arc), 0.02);
  EXPECT_LT(maxRelativeDifference(run(1.0, 0.5 * kPi, 137), arc), 0.05);

  // For contrast, the model applied to every 0.1 mm increment would shrink the along-track variance
  // 500-fold: α3·Σ(1e-4 m)² = α3·1e-4 m² instead of α3·20·(0.05 m)².
  Pose2 mean;
  Eigen::Matrix3d per_increment = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 10000; ++i) propagateGaussian(&mean, &per_increment, {0.0, 1e-4, 0.0}, o.model);
  EXPECT_LT(per_increment(0, 0), coarse(0, 0) / 100.0);
}

TEST(PathIntegrator, TurnInPlaceClosesSegmentsByAngle) {
  // 1 rad in 0.01 rad steps: segments of 0.35, 0.35 and an open 0.30. With δt = 0 each segment is
  // (δr1 = 0, 0, δr2 = Δθ): heading variance α1·ΣΔθ², and translation noise α4·Δθ² along the
  // heading at the segment's start (G = I when δt = 0).
  const PathIntegratorOptions o = notesOptions();
  PathIntegrator integrator(o);
  driveArc(&integrator, 0.0, 1.0, 100);
  const double turns[] = {0.35, 0.35, 0.30};
  const double starts[] = {0.0, 0.35, 0.70};
  Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d u(std::cos(starts[k]), std::sin(starts[k]));
    expected.topLeftCorner<2, 2>() += o.model.alpha4 * turns[k] * turns[k] * u * u.transpose();
    expected(2, 2) += o.model.alpha1 * turns[k] * turns[k];
  }
  EXPECT_LT(maxRelativeDifference(integrator.covariance(), expected), 1e-9)
      << integrator.covariance() << "\n" << expected;
  EXPECT_EQ(integrator.distanceTravelled_m(), 0.0);
}

TEST(PathIntegrator, BackwardDrivingIsAsUncertainAsForward) {
  // A segment driven backwards is a negative translation, not two half turns (which would add
  // α1·π² of heading variance per segment).
  const PathIntegratorOptions o = notesOptions();
  PathIntegrator forward(o);
  PathIntegrator backward(o);
  driveArc(&forward, 0.3, 0.2, 60);
  driveArc(&backward, -0.3, -0.2, 60);  // the mirror path: x → −x, y → y
  const Eigen::Matrix3d F = forward.covariance();
  const Eigen::Matrix3d B = backward.covariance();
  EXPECT_NEAR(B(0, 0), F(0, 0), 1e-12 * F(0, 0));
  EXPECT_NEAR(B(1, 1), F(1, 1), 1e-9 * F(1, 1));
  EXPECT_NEAR(B(2, 2), F(2, 2), 1e-12 * F(2, 2));
  EXPECT_LT(B(2, 2), 0.01);
  EXPECT_NEAR(backward.distanceTravelled_m(), 0.3, 1e-15);
}

TEST(PathIntegrator, TransitionIsTheProductOfJacobians) {
  // Each G is [[1,0,−Δy],[0,1,Δx],[0,0,1]] for its segment's displacement, and these multiply by
  // adding displacements: Φ = [[1,0,−(y−y_mark)],[0,1,x−x_mark],[0,0,1]], open segment included.
  PathIntegrator integrator(notesOptions());
  integrator.reset({0.2, 0.1, -0.4});
  driveArc(&integrator, 0.31, 1.2, 77);
  integrator.mark();
  EXPECT_EQ(integrator.transitionSinceMark(), Eigen::Matrix3d::Identity());
  const Pose2 at_mark = integrator.pose();
  driveArc(&integrator, 0.43, -2.0, 91);
  driveArc(&integrator, 0.021, 0.0, 3);  // leaves a segment open
  Eigen::Matrix3d expected = Eigen::Matrix3d::Identity();
  expected(0, 2) = -(integrator.pose().y - at_mark.y);
  expected(1, 2) = integrator.pose().x - at_mark.x;
  EXPECT_LT((integrator.transitionSinceMark() - expected).cwiseAbs().maxCoeff(), 1e-12)
      << integrator.transitionSinceMark();
}

TEST(PathIntegrator, CrossCovarianceMatchesMonteCarlo) {
  // Cov(P_mark, P_now) = C_mark·Φᵀ (notes §2) against 4000 seeded samples of sampleMotion along the
  // same segments. Each segment is an arc of 5 cm fed as 5 increments, so the segment ends are known;
  // a half segment is left open at the end. For normal data a sample covariance has standard error
  // √((σ_a²σ_b² + σ_ab²)/N); the bound is 5 of those (plus 5 % of the element for the first-order
  // error, which is far smaller at this noise level: heading σ ≈ 2°).
  const PathIntegratorOptions o = notesOptions();
  const double L = o.segment_length_m;
  const std::vector<double> before_mark = {0.2, -0.1, 0.0, 0.3, -0.25, 0.1};
  const std::vector<double> after_mark = {-0.3, 0.0, 0.2, 0.15, -0.1, 0.05};
  const Pose2 start{0.1, 0.2, 0.5};

  PathIntegrator integrator(o);
  integrator.reset(start);
  std::vector<Pose2> ends = {start};  // nominal segment boundaries
  for (double turn : before_mark) {
    driveArc(&integrator, L, turn, 5);
    ends.push_back(integrator.pose());
  }
  integrator.mark();
  const Eigen::Matrix3d C_mark = integrator.covariance();
  const std::size_t mark_index = ends.size() - 1;
  for (double turn : after_mark) {
    driveArc(&integrator, L, turn, 5);
    ends.push_back(integrator.pose());
  }
  driveArc(&integrator, 0.5 * L, 0.1, 3);
  ends.push_back(integrator.pose());
  const Eigen::Matrix3d C_now = integrator.covariance();
  const Eigen::Matrix3d cross = C_mark * integrator.transitionSinceMark().transpose();
  // Nominal ends follow integrateArc exactly, so the segments are the integrator's own.
  EXPECT_LT(poseDifference(ends.back(), integrator.pose()).norm(), 1e-15);

  const int n = 4000;
  Random rng(1998);
  std::vector<Eigen::Vector3d> at_mark(n);
  std::vector<Eigen::Vector3d> at_now(n);
  Eigen::Vector3d mean_mark = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_now = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    Pose2 p = start;
    for (std::size_t k = 1; k < ends.size(); ++k) {
      p = sampleMotion(p, OdometryIncrement::between(ends[k - 1], ends[k], 1e-4), o.model, rng);
      if (k == mark_index) at_mark[i] = poseDifference(p, ends[mark_index]);
    }
    at_now[i] = poseDifference(p, ends.back());
    mean_mark += at_mark[i] / n;
    mean_now += at_now[i] / n;
  }
  Eigen::Matrix3d sample_cross = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d sample_now = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    sample_cross += (at_mark[i] - mean_mark) * (at_now[i] - mean_now).transpose() / (n - 1);
    sample_now += (at_now[i] - mean_now) * (at_now[i] - mean_now).transpose() / (n - 1);
  }
  int strong = 0;  // elements far from 0, so that a zero cross-covariance would fail the test
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      const double se = std::sqrt((C_mark(a, a) * C_now(b, b) + cross(a, b) * cross(a, b)) / n);
      EXPECT_NEAR(sample_cross(a, b), cross(a, b), 5.0 * se + 0.05 * std::abs(cross(a, b)))
          << "Cov(P_mark, P_now)(" << a << ", " << b << ")";
      if (std::abs(cross(a, b)) > 10.0 * se) ++strong;
      const double se_now = std::sqrt((C_now(a, a) * C_now(b, b) + C_now(a, b) * C_now(a, b)) / n);
      EXPECT_NEAR(sample_now(a, b), C_now(a, b), 5.0 * se_now + 0.05 * std::abs(C_now(a, b)))
          << "Cov(P_now)(" << a << ", " << b << ")";
    }
  }
  EXPECT_GE(strong, 3);
}

TEST(PathIntegrator, ResetForgetsEverything) {
  const PathIntegratorOptions o = notesOptions();
  PathIntegrator used(o);
  driveArc(&used, 0.4, 0.8, 40);
  used.mark();
  driveArc(&used, 0.033, -0.2, 7);  // an open segment
  Eigen::Matrix3d C0 = Eigen::Matrix3d::Identity() * 1e-4;
  const Pose2 p0{1.0, -1.0, 0.25};
  used.reset(p0, C0);
  EXPECT_EQ(used.distanceTravelled_m(), 0.0);
  EXPECT_EQ(used.transitionSinceMark(), Eigen::Matrix3d::Identity());
  EXPECT_LT((used.covariance() - C0).cwiseAbs().maxCoeff(), 1e-20);
  EXPECT_EQ(used.pose().x, p0.x);

  PathIntegrator fresh(o);
  fresh.reset(p0, C0);
  driveArc(&used, 0.12, 0.3, 13);
  driveArc(&fresh, 0.12, 0.3, 13);
  EXPECT_EQ(used.pose().vector(), fresh.pose().vector());
  EXPECT_EQ(used.covariance(), fresh.covariance());
  EXPECT_EQ(used.transitionSinceMark(), fresh.transitionSinceMark());
}

TEST(PathIntegrator, RefusesNonFiniteInputAndKeepsItsState) {
  const PathIntegratorOptions o = notesOptions();
  PathIntegrator integrator(o);
  PathIntegrator twin(o);
  driveArc(&integrator, 0.07, 0.2, 9);  // one closed segment and an open one
  driveArc(&twin, 0.07, 0.2, 9);
  const Pose2 pose = integrator.pose();
  const Eigen::Matrix3d covariance = integrator.covariance();
  const Eigen::Matrix3d transition = integrator.transitionSinceMark();
  const double distance = integrator.distanceTravelled_m();
  const BodyIncrement bad[] = {{kNaN, 0.0}, {0.0, kNaN}, {kInf, 0.0}, {0.01, -kInf}};
  for (const auto& inc : bad) {
    EXPECT_THROW(integrator.addIncrement(inc), InvalidArgument);
    EXPECT_EQ(integrator.pose().vector(), pose.vector());
    EXPECT_EQ(integrator.covariance(), covariance);
    EXPECT_EQ(integrator.transitionSinceMark(), transition);
    EXPECT_EQ(integrator.distanceTravelled_m(), distance);
  }
  EXPECT_THROW(integrator.reset({kNaN, 0.0, 0.0}), InvalidArgument);
  Eigen::Matrix3d bad_covariance = Eigen::Matrix3d::Zero();
  bad_covariance(2, 2) = kInf;
  EXPECT_THROW(integrator.reset({}, bad_covariance), InvalidArgument);
  EXPECT_EQ(integrator.pose().vector(), pose.vector());
  // The open segment survived too: continuing gives what an untouched twin gives.
  driveArc(&integrator, 0.05, -0.1, 6);
  driveArc(&twin, 0.05, -0.1, 6);
  EXPECT_EQ(integrator.covariance(), twin.covariance());
  EXPECT_EQ(integrator.pose().vector(), twin.pose().vector());
}

}  // namespace
}  // namespace vgn
