// Tests of the snapshot operations (paper eqs 4, 7, 15; notes §1). Scenes are analytic: a robot at the
// origin with heading h sees at robot bearing θ the world bearing θ + h (REP-103, counter-clockwise), and
// the landmark intensity is a smooth function of the world bearing, so the expected views are computed
// here from the geometry, independently of rotated().
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/vision/snapshot.h"
#include "view_graph_nav/vision/snapshot_ops.h"

namespace vgn {
namespace {

constexpr int kN = 72;
constexpr double kPixel = kTwoPi / kN;

// Landmark intensity (grey levels) at world bearing γ: smooth, not symmetric, several frequencies.
double scene(double gamma) {
  return 120.0 + 40.0 * std::sin(gamma + 0.3) + 25.0 * std::cos(2.0 * gamma - 1.0) +
         15.0 * std::sin(5.0 * gamma + 0.7);
}

// What a robot with heading `heading` sees: pixel n looks along world bearing n·2π/N + heading.
Snapshot viewWithHeading(double heading, int n = kN) {
  Snapshot s;
  for (int i = 0; i < n; ++i) s.values.push_back(scene(i * kTwoPi / n + heading));
  return s;
}

Snapshot fromFunction(int n, double (*f)(double)) {
  Snapshot s;
  for (int i = 0; i < n; ++i) s.values.push_back(f(i * kTwoPi / n));
  return s;
}

Snapshot randomSnapshot(Random* rng, int n = kN) {
  Snapshot s;
  for (int i = 0; i < n; ++i) s.values.push_back(rng->uniform(0.0, 255.0));
  return s;
}

Snapshot constant(int n, double v) {
  Snapshot s;
  s.values.assign(static_cast<std::size_t>(n), v);
  return s;
}

double mean(const Snapshot& s) {
  double m = 0.0;
  for (double v : s.values) m += v;
  return m / s.size();
}

// ---------------------------------------------------------------------------------------------------
// requireValidSnapshot, normalized

TEST(RequireValidSnapshot, AcceptsFiniteAndRefusesEmptyNanAndInfinityNamingThePixel) {
  Random rng(1);
  EXPECT_NO_THROW(requireValidSnapshot(randomSnapshot(&rng), "test"));
  EXPECT_THROW(requireValidSnapshot(Snapshot{}, "test"), InvalidArgument);
  Snapshot s = randomSnapshot(&rng);
  s.values[17] = std::numeric_limits<double>::quiet_NaN();
  try {
    requireValidSnapshot(s, "home");
    FAIL() << "NaN accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("home"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("17"), std::string::npos) << e.what();
  }
  s.values[17] = -std::numeric_limits<double>::infinity();
  EXPECT_THROW(requireValidSnapshot(s, "test"), InvalidArgument);
}

TEST(Normalized, HasZeroMeanAndUnitNormAndIgnoresGainAndOffset) {
  Random rng(2);
  const Snapshot s = randomSnapshot(&rng);
  const Snapshot z = normalized(s);
  ASSERT_EQ(z.size(), s.size());
  double norm2 = 0.0;
  for (double v : z.values) norm2 += v * v;
  EXPECT_NEAR(mean(z), 0.0, 1e-15);
  EXPECT_NEAR(norm2, 1.0, 1e-12);
  Snapshot affine = s;
  for (double& v : affine.values) v = 3.5 * v - 40.0;
  const Snapshot za = normalized(affine);
  for (int i = 0; i < s.size(); ++i) EXPECT_NEAR(za[i], z[i], 1e-12);
}

TEST(Normalized, RefusesZeroVarianceIncludingRoundingResidueAndNonFinite) {
  EXPECT_THROW(normalized(constant(kN, 128.0)), InvalidArgument);
  EXPECT_THROW(normalized(constant(kN, 0.1)), InvalidArgument);  // the mean of 0.1s is not exactly 0.1
  EXPECT_THROW(normalized(constant(1, 7.0)), InvalidArgument);
  EXPECT_THROW(normalized(Snapshot{}), InvalidArgument);
  Snapshot s = viewWithHeading(0.0);
  s.values[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(normalized(s), InvalidArgument);
  // A tiny but real variation is accepted.
  Snapshot t = constant(kN, 100.0);
  t.values[5] = 100.001;
  EXPECT_NO_THROW(normalized(t));
}

// ---------------------------------------------------------------------------------------------------
// blurred

TEST(Blurred, ZeroSigmaIsTheIdentityAndNonFiniteSigmaIsRefused) {
  Random rng(3);
  const Snapshot s = randomSnapshot(&rng);
  EXPECT_EQ(blurred(s, 0.0).values, s.values);
  EXPECT_EQ(blurred(s, -1.0).values, s.values);
  EXPECT_THROW(blurred(s, std::numeric_limits<double>::quiet_NaN()), InvalidArgument);
  EXPECT_THROW(blurred(s, std::numeric_limits<double>::infinity()), InvalidArgument);
}

TEST(Blurred, ImpulseGivesAGaussianOfUnitMassCircularly) {
  const double sigma = 1.5;
  Snapshot impulse = constant(kN, 0.0);
  impulse.values[1] = 1.0;  // near the wrap, so the left tail wraps to the end of the image
  const Snapshot b = blurred(impulse, sigma);
  double mass = 0.0;
  for (double v : b.values) mass += v;
  EXPECT_NEAR(mass, 1.0, 1e-12);
  EXPECT_NEAR(b[0], b[2], 1e-15);                     // symmetric about the impulse
  EXPECT_NEAR(b[kN - 1], b[3], 1e-15);                // across the wrap
  EXPECT_NEAR(b[2] / b[1], std::exp(-1.0 / (2.0 * sigma * sigma)), 1e-12);
  EXPECT_NEAR(b[3] / b[1], std::exp(-4.0 / (2.0 * sigma * sigma)), 1e-12);
}

TEST(Blurred, PreservesTheMeanAndAttenuatesASineByTheGaussianTransfer) {
  // A sine of k cycles per image (ω = 2πk/N rad per pixel) keeps its phase and is scaled by
  // Σ g_j cos(ωj) / Σ g_j ≈ exp(−σ²ω²/2); the kernel is cut at 4σ (lost mass e^{−8}), so 1e-3 bounds both.
  const double sigma = 1.0;
  for (int k : {1, 3, 6, 10}) {
    Snapshot s;
    for (int i = 0; i < kN; ++i) s.values.push_back(50.0 + 20.0 * std::sin(kTwoPi * k * i / kN + 0.4));
    const Snapshot b = blurred(s, sigma);
    const double omega = kTwoPi * k / kN;
    const double gain = std::exp(-0.5 * sigma * sigma * omega * omega);
    EXPECT_NEAR(mean(b), 50.0, 1e-9);
    for (int i = 0; i < kN; ++i) {
      EXPECT_NEAR(b[i], 50.0 + 20.0 * gain * std::sin(kTwoPi * k * i / kN + 0.4), 20.0 * 1e-3) << "k " << k;
    }
  }
}

// ---------------------------------------------------------------------------------------------------
// rotated

TEST(Rotated, WholePixelAnglesAreExactCircularShiftsInEitherDirection) {
  Random rng(4);
  const Snapshot s = randomSnapshot(&rng);
  for (int k : {0, 1, 5, 36, 71, -1, -13, 72, 145}) {
    const Snapshot r = rotated(s, k * kPixel);
    for (int i = 0; i < kN; ++i) EXPECT_EQ(r[i], s[((i + k) % kN + kN) % kN]) << "k " << k << " pixel " << i;
  }
}

TEST(Rotated, IsTheViewAfterTurningCounterClockwise) {
  // REP-103 sign pin: a robot turned by +δ sees at robot bearing θ what was at θ + δ.
  const Snapshot home = viewWithHeading(0.0);
  for (int k : {3, -7, 20}) {
    const Snapshot turned = viewWithHeading(k * kPixel);
    const Snapshot r = rotated(home, k * kPixel);
    for (int i = 0; i < kN; ++i) EXPECT_NEAR(r[i], turned[i], 1e-9) << "k " << k;
  }
}

TEST(Rotated, FractionalAnglesInterpolateLinearly) {
  Random rng(5);
  const Snapshot s = randomSnapshot(&rng);
  const Snapshot half = rotated(s, 0.5 * kPixel);
  const Snapshot quarter_back = rotated(s, -0.25 * kPixel);
  for (int i = 0; i < kN; ++i) {
    EXPECT_NEAR(half[i], 0.5 * (s[i] + s[(i + 1) % kN]), 1e-9);
    EXPECT_NEAR(quarter_back[i], 0.75 * s[i] + 0.25 * s[(i + kN - 1) % kN], 1e-9);
  }
  // A smooth scene turned by a fraction of a pixel: linear interpolation error ≤ h²/8·max|I''|, with
  // h = 5° and |I''| ≤ 40 + 100 + 375 grey levels per rad².
  const double delta = degToRad(2.3);
  const Snapshot r = rotated(viewWithHeading(0.0), delta);
  const Snapshot expected = viewWithHeading(delta);
  for (int i = 0; i < kN; ++i) EXPECT_NEAR(r[i], expected[i], kPixel * kPixel / 8.0 * 515.0);
  EXPECT_THROW(rotated(s, std::numeric_limits<double>::quiet_NaN()), InvalidArgument);
}

// ---------------------------------------------------------------------------------------------------
// dCorr (eq. 4)

TEST(DCorr, IsOneForTheSameViewAndInvariantToWholePixelRotationAndGreyAffineChanges) {
  Random rng(6);
  const Snapshot a = randomSnapshot(&rng);
  EXPECT_NEAR(dCorr(a, a), 1.0, 1e-12);
  const Snapshot b = randomSnapshot(&rng);
  const double d = dCorr(a, b);
  EXPECT_GT(d, -1.0);
  EXPECT_LT(d, 1.0);
  for (int k : {1, 17, 40, 71}) {
    EXPECT_NEAR(dCorr(a, rotated(b, k * kPixel)), d, 1e-12) << k;
    EXPECT_NEAR(dCorr(rotated(a, k * kPixel), b), d, 1e-12) << k;
    EXPECT_NEAR(dCorr(a, rotated(a, k * kPixel)), 1.0, 1e-12) << k;
  }
  Snapshot b2 = b;
  for (double& v : b2.values) v = 0.5 * v + 30.0;
  EXPECT_NEAR(dCorr(a, b2), d, 1e-12);
  EXPECT_NEAR(dCorr(b, a), d, 1e-12);
}

double sin2(double t) { return std::sin(2.0 * t); }
double sin3(double t) { return std::sin(3.0 * t); }

TEST(DCorr, IsZeroForDifferentFourierModesAndSeesContrastInversionAsDifferent) {
  // Σ_n sin(2θ_n) sin(3θ_{n+k}) = 0 for every k: the modes are orthogonal on the 72-pixel circle.
  EXPECT_NEAR(dCorr(fromFunction(kN, sin2), fromFunction(kN, sin3)), 0.0, 1e-12);
  // A negated asymmetric scene: no rotation makes it correlate as well as the original.
  const Snapshot a = viewWithHeading(0.0);
  Snapshot neg = a;
  for (double& v : neg.values) v = 255.0 - v;
  EXPECT_LT(dCorr(a, neg), 0.9);
}

TEST(DCorr, RefusesMismatchedSizesNanAndZeroVariance) {
  Random rng(7);
  const Snapshot a = randomSnapshot(&rng, kN);
  EXPECT_THROW(dCorr(a, randomSnapshot(&rng, kN - 1)), InvalidArgument);
  EXPECT_THROW(dCorr(a, constant(kN, 9.0)), InvalidArgument);
  Snapshot nan = a;
  nan.values[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(dCorr(nan, a), InvalidArgument);
}

// ---------------------------------------------------------------------------------------------------
// headingOffset (eq. 15)

TEST(HeadingOffset, RobotTurnedByPlusDeltaGivesPlusDeltaForWholePixels) {
  // υ = φ_t − φ_r: the current heading minus the recording heading (REP-103 sign pin).
  const Snapshot home = viewWithHeading(0.0);
  for (int k : {0, 1, 4, -4, 20, -35, 36}) {
    const double delta = k * kPixel;
    const double upsilon = headingOffset(viewWithHeading(delta), home);
    EXPECT_NEAR(upsilon, wrapAngle(delta), 1e-9) << "k " << k;
  }
  // 180° is reported as +π (the range is (−π, π]).
  EXPECT_NEAR(headingOffset(viewWithHeading(kPi), home), kPi, 1e-9);
}

TEST(HeadingOffset, RecoversSubPixelOffsetsByParabolicInterpolation) {
  // 2.3° is 0.46 px. The correlation of this smooth scene is close to a parabola over ±1 px around its
  // peak; measured errors are below 0.01° (0.002 px), the bound is 0.05 px = 0.25°, a tenth of what
  // whole-pixel argmax rounding gives (up to 2.5°).
  const Snapshot home = viewWithHeading(0.0);
  for (double deg : {2.3, -2.3, 1.0, 12.7, -97.4, 178.2}) {
    const double delta = degToRad(deg);
    const double upsilon = headingOffset(viewWithHeading(delta), home);
    EXPECT_NEAR(wrapAngle(upsilon - delta), 0.0, 0.05 * kPixel) << deg << "°: got " << radToDeg(upsilon);
  }
}

TEST(HeadingOffset, AlignsTheViewsBothWaysAndIsAntisymmetric) {
  Random rng(8);
  const Snapshot home = randomSnapshot(&rng);
  const Snapshot current = rotated(home, 13 * kPixel);
  const double upsilon = headingOffset(current, home);
  EXPECT_NEAR(upsilon, 13 * kPixel, 1e-9);
  const Snapshot back = rotated(current, -upsilon);
  for (int i = 0; i < kN; ++i) EXPECT_NEAR(back[i], home[i], 1e-9);
  EXPECT_NEAR(headingOffset(home, current), -13 * kPixel, 1e-9);
}

TEST(HeadingOffset, RefusesMismatchedSizesNanAndZeroVariance) {
  Random rng(9);
  const Snapshot a = randomSnapshot(&rng);
  EXPECT_THROW(headingOffset(a, randomSnapshot(&rng, kN + 1)), InvalidArgument);
  EXPECT_THROW(headingOffset(a, constant(kN, 1.0)), InvalidArgument);
  Snapshot nan = a;
  nan.values[71] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(headingOffset(a, nan), InvalidArgument);
}

// ---------------------------------------------------------------------------------------------------
// localImageVariation (eq. 7)

// Images linear in the position, I_n(x, y) = c_n + a_n x + b_n y: central differences are exact.
struct LinearImages {
  std::vector<double> a, b, c;
  Snapshot at(double x, double y) const {
    Snapshot s;
    for (std::size_t i = 0; i < a.size(); ++i) s.values.push_back(c[i] + a[i] * x + b[i] * y);
    return s;
  }
  double liv(double x, double y, double h) const {
    return localImageVariation(at(x + h, y), at(x - h, y), at(x, y + h), at(x, y - h), h);
  }
};

TEST(LocalImageVariation, MatchesTheClosedFormForLinearImages) {
  // a_n = 100 cos θ_n, b_n = 100 sin θ_n: Σa² = Σb² = 100²·N/2, Σab = 0, so liv = 100²·N/2.
  LinearImages img;
  for (int i = 0; i < kN; ++i) {
    img.a.push_back(100.0 * std::cos(i * kPixel));
    img.b.push_back(100.0 * std::sin(i * kPixel));
    img.c.push_back(128.0);
  }
  for (double h : {0.005, 0.02, 0.1}) {
    EXPECT_NEAR(img.liv(0.3, -0.2, h), 1e4 * kN / 2.0, 1e-6 * 1e4 * kN) << h;
  }
  // General gradients: liv² = (Σa²)(Σb²) − (Σab)².
  Random rng(10);
  LinearImages r;
  double saa = 0.0, sbb = 0.0, sab = 0.0;
  for (int i = 0; i < kN; ++i) {
    r.a.push_back(rng.uniform(-200.0, 200.0));
    r.b.push_back(rng.uniform(-200.0, 200.0));
    r.c.push_back(rng.uniform(50.0, 200.0));
    saa += r.a.back() * r.a.back();
    sbb += r.b.back() * r.b.back();
    sab += r.a.back() * r.b.back();
  }
  const double expected = std::sqrt(saa * sbb - sab * sab);
  EXPECT_NEAR(r.liv(0.0, 0.0, 0.01), expected, 1e-7 * expected);
}

TEST(LocalImageVariation, IsZeroWhenTheImageVariesInOneDirectionOnlyAndScalesWithTheSquareOfContrast) {
  LinearImages one;
  for (int i = 0; i < kN; ++i) {
    one.a.push_back(50.0 * std::sin(3.0 * i * kPixel));
    one.b.push_back(-2.0 * one.a.back());  // gradient always along (1, −2)
    one.c.push_back(100.0);
  }
  // Σa² ≈ 1e5 here: a cancelling formula would leave ~1e-3; the sum of squared cross products ~1e-8.
  EXPECT_NEAR(one.liv(0.0, 0.0, 0.01), 0.0, 1e-6);
  LinearImages img, twice;
  for (int i = 0; i < kN; ++i) {
    img.a.push_back(std::cos(i * kPixel) + 0.3);
    img.b.push_back(std::sin(2.0 * i * kPixel));
    img.c.push_back(10.0);
    twice.a.push_back(2.0 * img.a.back());
    twice.b.push_back(2.0 * img.b.back());
    twice.c.push_back(10.0);
  }
  EXPECT_NEAR(twice.liv(0.0, 0.0, 0.01), 4.0 * img.liv(0.0, 0.0, 0.01), 1e-9);
}

TEST(LocalImageVariation, RefusesBadStepMismatchedSizesAndNan) {
  Random rng(11);
  const Snapshot a = randomSnapshot(&rng), b = randomSnapshot(&rng), c = randomSnapshot(&rng);
  EXPECT_NO_THROW(localImageVariation(a, b, c, a, 0.01));
  EXPECT_THROW(localImageVariation(a, b, c, a, 0.0), InvalidArgument);
  EXPECT_THROW(localImageVariation(a, b, c, a, -0.01), InvalidArgument);
  EXPECT_THROW(localImageVariation(a, b, c, a, std::numeric_limits<double>::quiet_NaN()), InvalidArgument);
  EXPECT_THROW(localImageVariation(a, b, c, randomSnapshot(&rng, kN - 2), 0.01), InvalidArgument);
  Snapshot nan = b;
  nan.values[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(localImageVariation(a, nan, c, a, 0.01), InvalidArgument);
}

}  // namespace
}  // namespace vgn
