// Tests of image warping and min-warping (notes §1). The synthetic scenes satisfy the equal-distance
// assumption exactly: landmarks on a circle of radius R around the snapshot place, intensity a smooth
// function of the landmark's angular position γ on the circle. Views are computed here by intersecting
// each pixel's ray with the circle (independently of the warping formula), for a robot at ρR in direction
// α from the snapshot place (snapshot frame) with heading ψ. The arena test renders views with the
// panoramic camera in the shipped cluttered arena.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/sim/panorama_renderer.h"
#include "view_graph_nav/vision/snapshot.h"
#include "view_graph_nav/vision/warping.h"

#ifndef VGN_SOURCE_DIR
#error "VGN_SOURCE_DIR must name the repository root"
#endif

namespace vgn {
namespace {

constexpr int kN = 72;
constexpr double kStep = kTwoPi / kN;  // α and ψ grid step of the default options (5°)
constexpr double kRadius = 1.0;        // R of the landmark circle

// Intensity of the landmark at angular position γ on the circle.
double landmark(double gamma) {
  return 120.0 + 40.0 * std::sin(gamma + 0.3) + 25.0 * std::cos(2.0 * gamma - 1.0) +
         15.0 * std::sin(5.0 * gamma + 0.7) + 10.0 * std::cos(7.0 * gamma + 2.0);
}

// The view from `position` (snapshot frame, inside the circle) with heading `heading`: pixel n's ray at
// world bearing heading + n·2π/N meets the circle at p + t·d, t = −p·d + sqrt((p·d)² − |p|² + R²).
Snapshot circleView(const Eigen::Vector2d& position, double heading, int n = kN) {
  Snapshot s;
  for (int i = 0; i < n; ++i) {
    const double u = heading + i * kTwoPi / n;
    const Eigen::Vector2d d(std::cos(u), std::sin(u));
    const double pd = position.dot(d);
    const double t = -pd + std::sqrt(pd * pd - position.squaredNorm() + kRadius * kRadius);
    const Eigen::Vector2d hit = position + t * d;
    s.values.push_back(landmark(std::atan2(hit.y(), hit.x())));
  }
  return s;
}

Snapshot homeView(int n = kN) { return circleView(Eigen::Vector2d::Zero(), 0.0, n); }

// The current view under the hypothesis (α, ψ, ρ).
Snapshot currentView(double alpha, double psi, double rho, int n = kN) {
  return circleView(rho * kRadius * Eigen::Vector2d(std::cos(alpha), std::sin(alpha)), psi, n);
}

Snapshot randomSnapshot(Random* rng, int n = kN) {
  Snapshot s;
  for (int i = 0; i < n; ++i) s.values.push_back(rng->uniform(0.0, 255.0));
  return s;
}

double angleError(double a, double b) { return std::fabs(wrapAngle(a - b)); }

std::string describe(const HomingEstimate& e) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "α %.2f° ψ %.2f° ρ %.3f β %.2f° ssd %.4g", radToDeg(e.alpha_rad),
                radToDeg(e.psi_rad), e.distance_ratio, radToDeg(e.home_direction_rad), e.ssd);
  return buf;
}

struct Hypothesis {
  double alpha_deg;
  double psi_deg;
  double rho;
};

// On the default grid: α, ψ multiples of 5°, ρ multiples of 0.05.
const std::vector<Hypothesis>& onGridCases() {
  static const std::vector<Hypothesis> cases = {
      {0.0, 0.0, 0.3},     {45.0, 30.0, 0.5},  {-100.0, 135.0, 0.25}, {170.0, -60.0, 0.7},
      {270.0, 5.0, 0.1},   {15.0, 180.0, 0.4}, {-35.0, -90.0, 0.6},   {120.0, 245.0, 0.15},
  };
  return cases;
}

// Asserts that the estimate is exactly the grid hypothesis and β = α + π − ψ.
void expectExact(const HomingEstimate& e, const Hypothesis& h, const std::string& what) {
  const double alpha = degToRad(h.alpha_deg), psi = degToRad(h.psi_deg);
  EXPECT_LT(angleError(e.alpha_rad, alpha), 1e-9) << what << ": " << describe(e);
  EXPECT_LT(angleError(e.psi_rad, psi), 1e-9) << what << ": " << describe(e);
  EXPECT_NEAR(e.distance_ratio, h.rho, 1e-9) << what << ": " << describe(e);
  EXPECT_LT(angleError(e.home_direction_rad, alpha + kPi - psi), 1e-9) << what << ": " << describe(e);
}

// Different kernels (fused multiply-adds or not): the same hypothesis, SSDs equal to float rounding.
void expectSameHypothesis(const HomingEstimate& a, const HomingEstimate& b, const std::string& what) {
  EXPECT_EQ(a.alpha_rad, b.alpha_rad) << what;
  EXPECT_EQ(a.psi_rad, b.psi_rad) << what;
  EXPECT_EQ(a.distance_ratio, b.distance_ratio) << what;
  EXPECT_NEAR(a.ssd, b.ssd, 1e-4 * (1.0 + a.ssd)) << what;
}

void expectSameEstimate(const HomingEstimate& a, const HomingEstimate& b, const std::string& what) {
  EXPECT_EQ(a.alpha_rad, b.alpha_rad) << what;
  EXPECT_EQ(a.psi_rad, b.psi_rad) << what;
  EXPECT_EQ(a.distance_ratio, b.distance_ratio) << what;
  EXPECT_EQ(a.home_direction_rad, b.home_direction_rad) << what;
#if defined(__FMA__)
  // A build with FMA contraction may fuse a multiply-add in one path and not the other.
  EXPECT_NEAR(a.ssd, b.ssd, 1e-5 * (1.0 + a.ssd)) << what;
#else
  EXPECT_EQ(a.ssd, b.ssd) << what;  // same float operations in the same order
#endif
}

WarpingOptions smallGrid() {
  WarpingOptions o;
  o.alpha_steps = 24;
  o.psi_steps = 36;
  o.rho_steps = 8;
  o.rho_max = 0.7;
  return o;
}

// ---------------------------------------------------------------------------------------------------
// The warping formula and β (sign conventions first)

TEST(WarpedBearing, IsTheBearingOfTheLandmarkSeenFromTheCurrentPose) {
  // A landmark at bearing θ on the circle, seen from ρR·(cos α, sin α) with heading ψ.
  Random rng(101);
  for (int trial = 0; trial < 2000; ++trial) {
    const double theta = rng.uniform(-kPi, kPi), alpha = rng.uniform(-kPi, kPi), psi = rng.uniform(-kPi, kPi);
    const double rho = rng.uniform(0.0, 0.99);
    const Eigen::Vector2d l = kRadius * Eigen::Vector2d(std::cos(theta), std::sin(theta));
    const Eigen::Vector2d p = rho * kRadius * Eigen::Vector2d(std::cos(alpha), std::sin(alpha));
    const double expected = std::atan2(l.y() - p.y(), l.x() - p.x()) - psi;
    EXPECT_LT(angleError(warpedBearing(theta, alpha, psi, rho), expected), 1e-9)
        << "θ " << theta << " α " << alpha << " ψ " << psi << " ρ " << rho;
  }
  // Hand-checked case: from (0.5, 0) (α = 0, ρ = 0.5) the landmark at θ = 90°, (0, 1), lies at
  // atan2(1, −0.5) = 116.57°; turned by ψ = 30°, at 86.57° in the robot frame.
  EXPECT_NEAR(radToDeg(warpedBearing(kPi / 2, 0.0, degToRad(30.0), 0.5)), 116.56505117707799 - 30.0, 1e-9);
  EXPECT_NEAR(warpedBearing(1.0, 2.0, 0.5, 0.0), 0.5, 1e-15);  // ρ = 0: a pure rotation
}

TEST(HomeDirection, IsTheBearingOfTheSnapshotPlaceInTheCurrentRobotFrame) {
  Random rng(102);
  for (int trial = 0; trial < 500; ++trial) {
    const double alpha = rng.uniform(-kPi, kPi), psi = rng.uniform(-kPi, kPi);
    const Eigen::Vector2d p(std::cos(alpha), std::sin(alpha));  // any distance
    const double expected = std::atan2(-p.y(), -p.x()) - psi;
    EXPECT_LT(angleError(homeDirection(alpha, psi), expected), 1e-12);
    EXPECT_GT(homeDirection(alpha, psi), -kPi);
    EXPECT_LE(homeDirection(alpha, psi), kPi);
  }
  // Robot east of home (α = 0) facing north (ψ = 90°): home, to the west, is on its left at +90°;
  // facing south it is on its right at −90°.
  EXPECT_NEAR(homeDirection(0.0, kPi / 2), kPi / 2, 1e-15);
  EXPECT_NEAR(homeDirection(0.0, -kPi / 2), -kPi / 2, 1e-15);
}

// ---------------------------------------------------------------------------------------------------
// Options and construction

TEST(WarpingOptions, DefaultsAreValidAndEachBadFieldIsRefusedByName) {
  EXPECT_NO_THROW(WarpingOptions().validate());
  struct Bad {
    const char* field;
    void (*apply)(WarpingOptions*);
  };
  const Bad bad[] = {
      {"alpha_steps", [](WarpingOptions* o) { o->alpha_steps = 0; }},
      {"psi_steps", [](WarpingOptions* o) { o->psi_steps = -3; }},
      {"rho_steps", [](WarpingOptions* o) { o->rho_steps = 1; }},
      {"rho_max", [](WarpingOptions* o) { o->rho_max = 1.0; }},
      {"rho_max", [](WarpingOptions* o) { o->rho_max = 0.0; }},
      {"rho_max", [](WarpingOptions* o) { o->rho_max = std::numeric_limits<double>::quiet_NaN(); }},
      {"blur_sigma_px", [](WarpingOptions* o) { o->blur_sigma_px = -0.5; }},
      {"blur_sigma_px",
       [](WarpingOptions* o) { o->blur_sigma_px = std::numeric_limits<double>::infinity(); }},
  };
  for (const Bad& b : bad) {
    WarpingOptions o;
    b.apply(&o);
    try {
      o.validate();
      ADD_FAILURE() << b.field << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(b.field), std::string::npos) << e.what();
    }
    EXPECT_THROW(ImageWarping(kN, o), InvalidArgument) << b.field;
    EXPECT_THROW(MinWarping(kN, o), InvalidArgument) << b.field;
  }
  WarpingOptions edge;
  edge.alpha_steps = 1;
  edge.psi_steps = 1;
  edge.rho_steps = 2;
  edge.blur_sigma_px = 0.0;
  EXPECT_NO_THROW(edge.validate());
}

TEST(ImageWarping, RefusesTooFewPixelsAndHugeTables) {
  EXPECT_THROW(ImageWarping(1, WarpingOptions()), InvalidArgument);
  EXPECT_THROW(MinWarping(0, WarpingOptions()), InvalidArgument);
  WarpingOptions huge;
  huge.alpha_steps = 100000;
  huge.rho_steps = 1000;
  EXPECT_THROW(ImageWarping(kN, huge), InvalidArgument);
  EXPECT_NO_THROW(ImageWarping(2, WarpingOptions()));
}

TEST(MakeSnapshotHoming, BuildsBothMethodsByNameAndRefusesOthers) {
  EXPECT_EQ(makeSnapshotHoming("warping", kN, WarpingOptions())->name(), "warping");
  EXPECT_EQ(makeSnapshotHoming("min-warping", kN, WarpingOptions())->name(), "min-warping");
  try {
    makeSnapshotHoming("Warping", kN, WarpingOptions());
    FAIL() << "unknown method accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("Warping"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------------
// Invalid inputs (both methods, both search paths)

TEST(SnapshotHoming, RefusesMismatchedSizesNonFiniteValuesAndZeroVariance) {
  Random rng(103);
  const Snapshot good = randomSnapshot(&rng);
  Snapshot nan = good;
  nan.values[10] = std::numeric_limits<double>::quiet_NaN();
  Snapshot inf = good;
  inf.values[0] = std::numeric_limits<double>::infinity();
  Snapshot flat;
  flat.values.assign(kN, 42.0);
  const Snapshot short_one = randomSnapshot(&rng, kN - 1);
  const WarpingOptions o = smallGrid();
  const ImageWarping warping(kN, o);
  const MinWarping min_warping(kN, o);
  const SnapshotHoming* methods[] = {&warping, &min_warping};
  for (const SnapshotHoming* m : methods) {
    EXPECT_NO_THROW(m->estimate(good, good)) << m->name();
    EXPECT_THROW(m->estimate(good, short_one), InvalidArgument) << m->name();
    EXPECT_THROW(m->estimate(short_one, short_one), InvalidArgument) << m->name();  // not the built size
    EXPECT_THROW(m->estimate(good, Snapshot{}), InvalidArgument) << m->name();
    EXPECT_THROW(m->estimate(nan, good), InvalidArgument) << m->name();
    EXPECT_THROW(m->estimate(good, inf), InvalidArgument) << m->name();
    EXPECT_THROW(m->estimate(flat, good), InvalidArgument) << m->name();
    EXPECT_THROW(m->estimate(good, flat), InvalidArgument) << m->name();
  }
  EXPECT_THROW(warping.estimateStraightforward(good, short_one), InvalidArgument);
  EXPECT_THROW(warping.estimateStraightforward(nan, good), InvalidArgument);
  EXPECT_THROW(min_warping.estimateStraightforward(good, flat), InvalidArgument);
  try {
    warping.estimate(good, flat);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("current"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------------
// Image warping on the equal-distance circle

TEST(ImageWarping, RecoversOnGridHypothesesExactlyWithAndWithoutBlur) {
  const Snapshot home = homeView();
  for (double blur : {1.0, 0.0}) {
    WarpingOptions o;
    o.blur_sigma_px = blur;
    const ImageWarping warping(kN, o);
    for (const Hypothesis& h : onGridCases()) {
      const Snapshot current = currentView(degToRad(h.alpha_deg), degToRad(h.psi_deg), h.rho);
      const HomingEstimate e = warping.estimate(home, current);
      expectExact(e, h, "blur " + std::to_string(blur));
      EXPECT_GT(e.similarity, 0.99) << describe(e);
    }
  }
}

// Random hypotheses between the grid points, ρ in [0.1, 0.8]. No grid hypothesis fits exactly, so the
// search trades the ψ rounding (up to half a step) against α, which is weakly determined when ρ is small
// (the displacement is only ≈ ρ·sin(θ − α)). Bounds, from 40 seeded trials of each method (worst seen):
// warping ψ ≤ ½ step (2.4°), ρ ≤ 1 step (0.043), β ≤ 2 steps (9.4°), α ≤ 3 steps (11.4°); min-warping,
// which lets each column choose its own ρ and so fits wrong hypotheses more easily, ψ ≤ 2 steps (8.2°),
// ρ ≤ 2 steps (0.058), β ≤ 4 steps (19.4°), α ≤ 5 steps (21.4°).
struct OffGridBounds {
  double alpha, psi, rho, beta;
};

void checkOffGrid(const SnapshotHoming& method, const OffGridBounds& bound, std::uint64_t seed) {
  const Snapshot home = homeView();
  Random rng(seed);
  double worst_beta = 0.0, worst_alpha = 0.0;
  for (int trial = 0; trial < 40; ++trial) {
    const double alpha = rng.uniform(-kPi, kPi), psi = rng.uniform(-kPi, kPi), rho = rng.uniform(0.1, 0.8);
    const HomingEstimate e = method.estimate(home, currentView(alpha, psi, rho));
    const std::string what = method.name() + " trial " + std::to_string(trial) + ": " + describe(e);
    EXPECT_LE(angleError(e.alpha_rad, alpha), bound.alpha) << what;
    EXPECT_LE(angleError(e.psi_rad, psi), bound.psi) << what;
    EXPECT_LE(std::fabs(e.distance_ratio - rho), bound.rho) << what;
    const double beta_error = angleError(e.home_direction_rad, alpha + kPi - psi);
    EXPECT_LE(beta_error, bound.beta) << what;
    worst_beta = std::max(worst_beta, beta_error);
    worst_alpha = std::max(worst_alpha, angleError(e.alpha_rad, alpha));
  }
  std::printf("[ info ] %s, off-grid circle scenes: worst α error %.1f°, worst β error %.1f°\n",
              method.name().c_str(), radToDeg(worst_alpha), radToDeg(worst_beta));
}

TEST(ImageWarping, OffGridHypothesesRoundPsiToTheNearestStepAndKeepBetaWithinTwoSteps) {
  const OffGridBounds bounds{3 * kStep, 0.5 * kStep + 1e-9, 0.05 + 1e-9, 2 * kStep};
  checkOffGrid(ImageWarping(kN, WarpingOptions()), bounds, 104);
}

TEST(ImageWarping, PureRotationGivesZeroDistanceAndTheRotation) {
  const ImageWarping warping(kN, WarpingOptions());
  const Snapshot home = homeView();
  for (int k : {0, 1, 7, 36, 50, 71}) {
    const HomingEstimate e = warping.estimate(home, currentView(0.0, k * kStep, 0.0));
    EXPECT_EQ(e.distance_ratio, 0.0) << k << ": " << describe(e);
    EXPECT_LT(angleError(e.psi_rad, k * kStep), 1e-9) << k << ": " << describe(e);
    EXPECT_LT(e.ssd, 1e-4) << describe(e);  // an exact circular shift: zero up to float rounding
    EXPECT_NEAR(e.similarity, 1.0, 1e-6);
  }
  // Between grid rotations: ψ to the nearest step, still no translation.
  const HomingEstimate e = warping.estimate(home, currentView(0.0, degToRad(12.0), 0.0));
  EXPECT_EQ(e.distance_ratio, 0.0) << describe(e);
  EXPECT_LT(angleError(e.psi_rad, degToRad(10.0)), 1e-9) << describe(e);
}

TEST(ImageWarping, FractionalPsiGridUsesTheGeneralPathAndStillRecovers) {
  // psi_steps = 45 does not divide 72: ψ = 8° steps are fractional pixel shifts.
  WarpingOptions o;
  o.psi_steps = 45;
  o.alpha_steps = 36;
  o.rho_steps = 8;
  o.rho_max = 0.7;  // ρ in steps of 0.1
  const ImageWarping warping(kN, o);
  const Snapshot home = homeView();
  for (const Hypothesis& h : {Hypothesis{40.0, 48.0, 0.3}, Hypothesis{-110.0, -160.0, 0.6}}) {
    const Snapshot current = currentView(degToRad(h.alpha_deg), degToRad(h.psi_deg), h.rho);
    const HomingEstimate e = warping.estimate(home, current);
    expectExact(e, h, "psi_steps 45");
    expectSameEstimate(e, warping.estimateStraightforward(home, current), "psi_steps 45");
  }
}

TEST(ImageWarping, TablesAndStraightforwardSearchAgreeOnTheFullGrid) {
  const ImageWarping warping(kN, WarpingOptions());
  const Snapshot home = homeView();
  const Hypothesis h = onGridCases()[3];
  const Snapshot current = currentView(degToRad(h.alpha_deg), degToRad(h.psi_deg), h.rho);
  expectSameEstimate(warping.estimate(home, current), warping.estimateStraightforward(home, current),
                     "circle");
}

TEST(ImageWarping, TablesAndStraightforwardSearchAgreeOnRandomImagesAndGrids) {
  Random rng(106);
  for (int trial = 0; trial < 12; ++trial) {
    WarpingOptions o;
    o.alpha_steps = rng.uniformInt(1, 30);
    o.psi_steps = trial % 3 == 0 ? rng.uniformInt(1, 40) : (trial % 3 == 1 ? 36 : 24);
    o.rho_steps = rng.uniformInt(2, 8);
    o.rho_max = rng.uniform(0.2, 0.95);
    o.blur_sigma_px = rng.uniform(0.0, 2.0);
    const int n = trial % 2 == 0 ? kN : rng.uniformInt(10, 100);
    const ImageWarping warping(n, o);
    const Snapshot a = randomSnapshot(&rng, n), b = randomSnapshot(&rng, n);
    expectSameEstimate(warping.estimate(a, b), warping.estimateStraightforward(a, b),
                       "trial " + std::to_string(trial) + " N " + std::to_string(n));
  }
}

TEST(ImageWarping, PortableKernelFindsTheSameHypothesisAsTheDispatchedOne) {
  const ImageWarping fast(kN, WarpingOptions());
  const ImageWarping portable(kN, WarpingOptions(), WarpingKernel::kPortable);
  EXPECT_EQ(portable.kernelName(), "portable");
  EXPECT_TRUE(fast.kernelName() == "avx2" || fast.kernelName() == "portable") << fast.kernelName();
  std::printf("[ info ] dispatched kernel: %s\n", fast.kernelName().c_str());
  Random rng(107);
  for (int trial = 0; trial < 10; ++trial) {
    const Snapshot a = randomSnapshot(&rng), b = randomSnapshot(&rng);
    expectSameHypothesis(fast.estimate(a, b), portable.estimate(a, b), "trial " + std::to_string(trial));
  }
  // The portable kernel against its own straightforward search (unfused arithmetic), on a smaller grid.
  const ImageWarping small(kN, smallGrid(), WarpingKernel::kPortable);
  for (int trial = 0; trial < 3; ++trial) {
    const Snapshot a = randomSnapshot(&rng), b = randomSnapshot(&rng);
    expectSameEstimate(small.estimate(a, b), small.estimateStraightforward(a, b),
                       "portable, straightforward");
  }
}

TEST(ImageWarping, IdenticalViewsGiveTheIdentityHypothesis) {
  Random rng(108);
  const ImageWarping warping(kN, WarpingOptions());
  const Snapshot a = randomSnapshot(&rng);
  const HomingEstimate e = warping.estimate(a, a);
  EXPECT_EQ(e.distance_ratio, 0.0);
  EXPECT_EQ(e.psi_rad, 0.0);
  EXPECT_EQ(e.alpha_rad, 0.0);  // every α ties at ρ = 0; the first is kept
  EXPECT_EQ(e.ssd, 0.0);
  EXPECT_EQ(e.similarity, 1.0);
}

// ---------------------------------------------------------------------------------------------------
// Min-warping on the equal-distance circle

TEST(MinWarping, RecoversOnGridHypothesesExactly) {
  const MinWarping min_warping(kN, WarpingOptions());
  const Snapshot home = homeView();
  for (const Hypothesis& h : onGridCases()) {
    const HomingEstimate e =
        min_warping.estimate(home, currentView(degToRad(h.alpha_deg), degToRad(h.psi_deg), h.rho));
    expectExact(e, h, "min-warping");
  }
}

TEST(MinWarping, OffGridHypothesesStayWithinTheLooserMinWarpingBounds) {
  checkOffGrid(MinWarping(kN, WarpingOptions()), {5 * kStep, 2 * kStep, 0.1 + 1e-9, 4 * kStep}, 104);
}

TEST(MinWarping, PureRotationGivesZeroDistanceAndTheRotation) {
  const MinWarping min_warping(kN, WarpingOptions());
  const Snapshot home = homeView();
  for (int k : {0, 3, 36, 65}) {
    const HomingEstimate e = min_warping.estimate(home, currentView(0.0, k * kStep, 0.0));
    EXPECT_EQ(e.distance_ratio, 0.0) << k << ": " << describe(e);
    EXPECT_LT(angleError(e.psi_rad, k * kStep), 1e-9) << k << ": " << describe(e);
    EXPECT_LT(e.ssd, 1e-4) << describe(e);
  }
}

TEST(MinWarping, TablesAndStraightforwardSearchAgree) {
  const MinWarping full(kN, WarpingOptions());
  const Snapshot home = homeView();
  const Hypothesis h = onGridCases()[1];
  const Snapshot current = currentView(degToRad(h.alpha_deg), degToRad(h.psi_deg), h.rho);
  expectSameEstimate(full.estimate(home, current), full.estimateStraightforward(home, current), "circle");
  Random rng(110);
  for (int trial = 0; trial < 8; ++trial) {
    WarpingOptions o;
    o.alpha_steps = rng.uniformInt(1, 30);
    o.psi_steps = trial % 2 == 0 ? 72 : rng.uniformInt(1, 40);
    o.rho_steps = rng.uniformInt(2, 8);
    o.rho_max = rng.uniform(0.2, 0.95);
    const MinWarping m(kN, o);
    const Snapshot a = randomSnapshot(&rng), b = randomSnapshot(&rng);
    expectSameEstimate(m.estimate(a, b), m.estimateStraightforward(a, b), "trial " + std::to_string(trial));
  }
  const MinWarping portable(kN, WarpingOptions(), WarpingKernel::kPortable);
  for (int trial = 0; trial < 5; ++trial) {
    const Snapshot a = randomSnapshot(&rng), b = randomSnapshot(&rng);
    expectSameHypothesis(full.estimate(a, b), portable.estimate(a, b), "portable kernel");
  }
  const MinWarping small(kN, smallGrid(), WarpingKernel::kPortable);
  const Snapshot a = randomSnapshot(&rng), b = randomSnapshot(&rng);
  expectSameEstimate(small.estimate(a, b), small.estimateStraightforward(a, b), "portable, straightforward");
}

// ---------------------------------------------------------------------------------------------------
// Rendered views in the shipped cluttered arena

struct ArenaErrors {
  std::vector<double> warping_deg;
  std::vector<double> min_warping_deg;
};

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

// 20 seeded snapshot places, 8 start directions each at 20 cm (both poses obstacle-free for the robot
// disc), random headings; the error is the angle between β and the true bearing of the snapshot place
// in the current robot frame.
ArenaErrors arenaHomingErrors(bool noise) {
  const Arena arena = loadArena(std::string(VGN_SOURCE_DIR) + "/config/arenas/cluttered_300x300.yaml");
  const PanoramaRenderer camera(arena, CameraOptions());
  const ImageWarping warping(kN, WarpingOptions());
  const MinWarping min_warping(kN, WarpingOptions());
  Random rng(20070301);
  Random image_noise(7);
  ArenaErrors out;
  int places = 0;
  while (places < 20) {
    const Eigen::Vector2d home(rng.uniform(-1.4, 1.4), rng.uniform(-1.4, 1.4));
    if (!arena.discIsFree(home, kDefaultRobotRadius_m)) continue;
    ++places;
    const Pose2 home_pose{home.x(), home.y(), rng.uniform(-kPi, kPi)};
    const Snapshot snapshot = camera.render(home_pose, noise ? &image_noise : nullptr);
    const double offset = rng.uniform(0.0, kTwoPi / 8);
    for (int j = 0; j < 8; ++j) {
      const double dir = offset + j * kTwoPi / 8;
      const Eigen::Vector2d start = home + 0.2 * Eigen::Vector2d(std::cos(dir), std::sin(dir));
      const double heading = rng.uniform(-kPi, kPi);
      if (!arena.discIsFree(start, kDefaultRobotRadius_m)) continue;
      const Snapshot current = camera.render({start.x(), start.y(), heading}, noise ? &image_noise : nullptr);
      const double truth = std::atan2(home.y() - start.y(), home.x() - start.x()) - heading;
      out.warping_deg.push_back(
          radToDeg(angleError(warping.estimate(snapshot, current).home_direction_rad, truth)));
      out.min_warping_deg.push_back(
          radToDeg(angleError(min_warping.estimate(snapshot, current).home_direction_rad, truth)));
    }
  }
  return out;
}

// Warping: the brief's bound, 20°. Min-warping with one-pixel columns lets every column pick the best of
// 20 positions, which fits wrong hypotheses too; measured medians 33° (no noise) and 25° (noise), so its
// bound is 40°, still far better than chance (90°).
void checkArena(bool noise) {
  const ArenaErrors e = arenaHomingErrors(noise);
  ASSERT_GE(e.warping_deg.size(), 120u) << "too few free start poses";
  const char* label = noise ? "noise σ = 2" : "no noise";
  std::printf("[ info ] arena, 20 cm, %zu pairs, %s: warping median %.1f° p90 %.1f°; "
              "min-warping median %.1f° p90 %.1f°\n",
              e.warping_deg.size(), label, quantile(e.warping_deg, 0.5), quantile(e.warping_deg, 0.9),
              quantile(e.min_warping_deg, 0.5), quantile(e.min_warping_deg, 0.9));
  EXPECT_LT(quantile(e.warping_deg, 0.5), 20.0) << label;
  EXPECT_LT(quantile(e.min_warping_deg, 0.5), 40.0) << label;
}

TEST(ArenaHoming, MedianHomeDirectionErrorFrom20cmIsBelow20DegreesForWarping) { checkArena(false); }

TEST(ArenaHoming, WithImageNoiseMedianHomeDirectionErrorFrom20cmIsBelow20DegreesForWarping) {
  checkArena(true);
}

}  // namespace
}  // namespace vgn
