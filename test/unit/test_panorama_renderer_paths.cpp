// Tests of the panoramic camera, continued (test_panorama_renderer.cpp has the options, the analytic
// scenes and the frames): the fast path against the straightforward method, copies, refusals and the
// blind spot.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/sim/panorama_renderer.h"


#include "panorama_scenes.h"

namespace vgn {
namespace {

using namespace panorama_test;

// ---------------------------------------------------------------- fast path vs reference

TEST(PanoramaRenderer, FastPathMatchesStraightforwardMethod) {
  ArenaGeneratorOptions g;
  const std::vector<Arena> arenas = {mixedArena(), generateArena(g, 11), generateArena(g, 12)};
  CameraOptions wide;  // many elevation samples over a wide band, to see floors, tops and sky
  wide.pixels = 90;
  wide.azimuth_subrays = 3;
  wide.elevation_samples = 7;
  wide.elevation_min_rad = degToRad(-40.0);
  wide.elevation_max_rad = degToRad(40.0);
  for (const CameraOptions& c : {CameraOptions(), wide}) {
    for (std::size_t i = 0; i < arenas.size(); ++i) {
      const PanoramaRenderer r(arenas[i], c);
      double worst = 0.0;
      for (const Pose2& p : freePoses(arenas[i], 200, 100 + i)) {
        const Snapshot fast = r.render(p);
        const Snapshot ref = r.renderReference(p);
        ASSERT_EQ(fast.size(), ref.size());
        for (int n = 0; n < fast.size(); ++n) worst = std::max(worst, std::abs(fast[n] - ref[n]));
      }
      EXPECT_LE(worst, kTol) << "arena " << i;
    }
  }
}

TEST(PanoramaRenderer, CopiesRenderTheSame) {
  const Pose2 pose{0.2, 0.1, 1.0};
  Snapshot expected;
  std::vector<PanoramaRenderer> copies;
  {
    const PanoramaRenderer original(mixedArena(), CameraOptions());
    expected = original.render(pose);
    copies.push_back(original);
  }  // the original and its arena are gone
  EXPECT_EQ(copies[0].render(pose).values, expected.values);
}

TEST(PanoramaRenderer, RefusesPosesOutsideTheArena) {
  const PanoramaRenderer r(emptyArena(2.0, 2.0, 0.3, uniform(0.9)), CameraOptions());
  const double nan = std::nan("");
  for (const Pose2& p : {Pose2{nan, 0, 0}, Pose2{0, 0, nan}, Pose2{1.0, 0, 0}, Pose2{0, -1.5, 0},
                         Pose2{0, std::numeric_limits<double>::infinity(), 0}}) {
    EXPECT_THROW(r.render(p), InvalidArgument);
    EXPECT_THROW(r.renderReference(p), InvalidArgument);
  }
  EXPECT_NO_THROW(r.render({0.999, -0.999, 3.0}));
}

// ---------------------------------------------------------------- blind spot

TEST(PanoramaRenderer, BlindSpotPixelsAreTheOnesWhoseCentreIsInside) {
  CameraOptions c;
  c.blind_spot_width_rad = degToRad(15.0);  // centre π: pixel centres at 175°, 180°, 185° are inside
  const PanoramaRenderer r(emptyArena(2.0, 2.0, 0.3, uniform(0.9)), c);
  for (int n = 0; n < 72; ++n) EXPECT_EQ(r.inBlindSpot(n), n >= 35 && n <= 37) << n;
  c.blind_spot_width_rad = degToRad(30.0);  // 165° and 195° lie on the border: outside
  const PanoramaRenderer r30(emptyArena(2.0, 2.0, 0.3, uniform(0.9)), c);
  for (int n = 0; n < 72; ++n) EXPECT_EQ(r30.inBlindSpot(n), n >= 34 && n <= 38) << n;
  EXPECT_THROW(r.inBlindSpot(72), InvalidArgument);
}

TEST(PanoramaRenderer, BlindSpotInterpolationIsExactForALinearRamp) {
  const Arena a = emptyArena(2.0, 2.0, 0.3, uniform(0.9));
  CameraOptions c;
  c.blind_spot_width_rad = degToRad(15.0);
  {
    const PanoramaRenderer r(a, c);
    std::vector<double> v(72);
    for (int n = 0; n < 72; ++n) v[static_cast<std::size_t>(n)] = r.inBlindSpot(n) ? -99.0 : 3.0 * n + 7;
    r.fillBlindSpot(&v);
    for (int n = 0; n < 72; ++n) EXPECT_NEAR(v[static_cast<std::size_t>(n)], 3.0 * n + 7, 1e-12) << n;
    std::vector<double> wrong(71);
    EXPECT_THROW(r.fillBlindSpot(&wrong), InvalidArgument);
  }
  {
    // Across the wrap-around: spot centred on 0 (pixels 71, 0, 1), ramp linear in the signed offset.
    c.blind_spot_center_rad = 0.0;
    const PanoramaRenderer r(a, c);
    std::vector<double> v(72);
    auto ramp = [](int n) { return 2.0 * (n <= 36 ? n : n - 72) + 50.0; };
    for (int n = 0; n < 72; ++n) v[static_cast<std::size_t>(n)] = r.inBlindSpot(n) ? 0.0 : ramp(n);
    r.fillBlindSpot(&v);
    for (int n : {70, 71, 0, 1, 2}) EXPECT_NEAR(v[static_cast<std::size_t>(n)], ramp(n), 1e-12) << n;
  }
  {
    // A single valid pixel: every blind pixel takes its value.
    CameraOptions one;
    one.pixels = 3;  // centres 0°, 120°, 240°; a spot of 4 rad (±114.6°) around 180° blinds 1 and 2
    one.blind_spot_width_rad = 4.0;
    const PanoramaRenderer r(a, one);
    std::vector<double> v = {42.0, 1.0, 2.0};
    r.fillBlindSpot(&v);
    EXPECT_EQ(v, std::vector<double>({42.0, 42.0, 42.0}));
  }
}

TEST(PanoramaRenderer, BlindSpotInRenderInterpolatesTheNeighbours) {
  const Arena a = mixedArena();
  CameraOptions c;
  const PanoramaRenderer plain(a, c);
  c.blind_spot_width_rad = degToRad(15.0);
  c.blind_spot_center_rad = degToRad(-90.0);  // pixels 53, 54, 55 (265°, 270°, 275°)
  const PanoramaRenderer blind(a, c);
  for (const Pose2& p : freePoses(a, 10, 3)) {
    const Snapshot s0 = plain.render(p);
    const Snapshot s1 = blind.render(p);
    for (int n = 0; n < 72; ++n) {
      if (n >= 53 && n <= 55) {
        const double expected = s0[52] + (s0[56] - s0[52]) * (n - 52) / 4.0;
        EXPECT_NEAR(s1[n], expected, kTol) << n;
      } else {
        EXPECT_EQ(s1[n], s0[n]) << n;
      }
    }
  }
}

// ---------------------------------------------------------------- noise

// Every surface 0.5: the noiseless image is 127.5 everywhere, far from the clamps (> 60 σ).
TEST(PanoramaRenderer, NoiseHasTheRequestedStatistics) {
  Arena a = emptyArena(2.0, 2.0, 0.3, uniform(0.5));
  a.floor_reflectance = 0.5;
  a.sky_reflectance = 0.5;
  const PanoramaRenderer r(a, CameraOptions());  // noise_stddev 2
  const Pose2 pose{0.3, -0.2, 0.7};
  for (double v : r.render(pose).values) ASSERT_NEAR(v, 127.5, kTol);
  Random rng(20240501);
  const int renders = 2000;
  double sum = 0.0;
  double sum_sq = 0.0;
  double sum_lag = 0.0;
  long count = 0;
  for (int i = 0; i < renders; ++i) {
    const Snapshot s = r.render(pose, &rng);
    for (int n = 0; n < s.size(); ++n) {
      const double e = s[n] - 127.5;
      const double e_next = s[(n + 1) % s.size()] - 127.5;
      sum += e;
      sum_sq += e * e;
      sum_lag += e * e_next;
      ++count;
    }
  }
  // 144 000 residuals: standard error of the mean 2/√N = 0.0053, of the std σ/√(2N) = 0.0037, of the
  // lag-1 correlation 1/√N = 0.0026. Bounds at about 5 standard errors.
  const double mean = sum / count;
  const double stddev = std::sqrt(sum_sq / count - mean * mean);
  EXPECT_LT(std::abs(mean), 0.027);
  EXPECT_NEAR(stddev, 2.0, 0.019);
  EXPECT_LT(std::abs(sum_lag / count / (stddev * stddev)), 0.014);  // pixels independent
}

TEST(PanoramaRenderer, NoiseIsReproducibleAndClamped) {
  const PanoramaRenderer grey(mixedArena(), CameraOptions());
  Random a(5);
  Random b(5);
  Random other(6);
  const Pose2 pose{0.1, 0.2, 0.3};
  const Snapshot sa = grey.render(pose, &a);
  EXPECT_EQ(sa.values, grey.render(pose, &b).values);
  EXPECT_NE(sa.values, grey.render(pose, &other).values);
  EXPECT_NE(sa.values, grey.render(pose).values);

  // Black and white scenes: noise is clamped, so about half the pixels sit exactly on the bound
  // (binomial over 36 000 pixels: the share's standard error is 0.0026).
  for (double refl : {0.0, 1.0}) {
    Arena flat = emptyArena(2.0, 2.0, 0.3, uniform(refl));
    flat.floor_reflectance = refl;
    flat.sky_reflectance = refl;
    CameraOptions c;
    c.noise_stddev = 5.0;
    const PanoramaRenderer r(flat, c);
    Random rng(77);
    long at_bound = 0;
    long total = 0;
    for (int i = 0; i < 500; ++i) {
      for (double v : r.render(pose, &rng).values) {
        ASSERT_GE(v, 0.0);
        ASSERT_LE(v, 255.0);
        at_bound += v == 255.0 * refl ? 1 : 0;
        ++total;
      }
    }
    EXPECT_NEAR(static_cast<double>(at_bound) / total, 0.5, 0.015) << "reflectance " << refl;
  }
}

}  // namespace
}  // namespace vgn
