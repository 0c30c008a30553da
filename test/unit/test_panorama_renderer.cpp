// Tests of the panoramic camera (notes §7). The analytic scenes compute the expected pixels in the
// test from closed-form geometry (ray/segment intersection for the wall, the polar form of the ray/circle
// entry for pillars), independently of the renderer's and the RayCaster's intersection code.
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

// ---------------------------------------------------------------- options

TEST(CameraOptions, DefaultsAreValidAndMatchNotes) {
  const CameraOptions c;
  EXPECT_NO_THROW(c.validate());
  EXPECT_EQ(c.pixels, 72);
  EXPECT_GE(c.height_m, 0.08);
  EXPECT_LE(c.height_m, 0.10);
  EXPECT_LT(c.elevation_min_rad, 0.0);  // the band straddles the horizon
  EXPECT_GT(c.elevation_max_rad, 0.0);
  EXPECT_DOUBLE_EQ(c.noise_stddev, 2.0);
}

void expectRefused(const CameraOptions& c, const std::string& field) {
  try {
    c.validate();
    ADD_FAILURE() << "options with a bad " << field << " were accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "message is not one line";
  }
  EXPECT_THROW(PanoramaRenderer(emptyArena(2.0, 2.0, 0.3, uniform(0.9)), c), InvalidArgument);
}

TEST(CameraOptions, InvalidOptionsAreRefusedNamingTheField) {
  const double nan = std::nan("");
  const double inf = std::numeric_limits<double>::infinity();
  auto with = [](auto change) {
    CameraOptions c;
    change(c);
    return c;
  };
  expectRefused(with([](CameraOptions& c) { c.pixels = 0; }), "pixels");
  expectRefused(with([](CameraOptions& c) { c.pixels = -72; }), "pixels");
  expectRefused(with([](CameraOptions& c) { c.pixels = 1 << 30; }), "pixels");  // × subrays overflows
  expectRefused(with([](CameraOptions& c) { c.azimuth_subrays = 0; }), "azimuth_subrays");
  expectRefused(with([](CameraOptions& c) { c.elevation_samples = 0; }), "elevation_samples");
  expectRefused(with([&](CameraOptions& c) { c.height_m = nan; }), "height_m");
  expectRefused(with([&](CameraOptions& c) { c.height_m = inf; }), "height_m");
  expectRefused(with([](CameraOptions& c) { c.height_m = 0.0; }), "height_m");
  expectRefused(with([](CameraOptions& c) { c.height_m = -0.09; }), "height_m");
  expectRefused(with([](CameraOptions& c) { c.elevation_min_rad = c.elevation_max_rad; }),
                "elevation_min_rad");
  expectRefused(with([](CameraOptions& c) {
                  c.elevation_min_rad = 0.5;
                  c.elevation_max_rad = 0.4;
                }),
                "elevation_min_rad");
  expectRefused(with([&](CameraOptions& c) { c.elevation_min_rad = nan; }), "elevation_min_rad");
  expectRefused(with([&](CameraOptions& c) { c.elevation_max_rad = nan; }), "elevation_max_rad");
  expectRefused(with([](CameraOptions& c) { c.elevation_min_rad = -0.5 * kPi; }), "elevation_min_rad");
  expectRefused(with([](CameraOptions& c) { c.elevation_max_rad = 0.5 * kPi; }), "elevation_max_rad");
  expectRefused(with([](CameraOptions& c) { c.blind_spot_width_rad = -0.1; }), "blind_spot_width_rad");
  expectRefused(with([&](CameraOptions& c) { c.blind_spot_width_rad = nan; }), "blind_spot_width_rad");
  expectRefused(with([](CameraOptions& c) { c.blind_spot_width_rad = kTwoPi; }), "blind_spot_width_rad");
  expectRefused(with([&](CameraOptions& c) { c.blind_spot_center_rad = inf; }), "blind_spot_center_rad");
  expectRefused(with([](CameraOptions& c) { c.noise_stddev = -1.0; }), "noise_stddev");
  expectRefused(with([&](CameraOptions& c) { c.noise_stddev = nan; }), "noise_stddev");
  // Two pixels at 0 and π, a spot of 4 rad centred at π/2 covers both centres (π/2 < 2): nothing left.
  expectRefused(with([](CameraOptions& c) {
                  c.pixels = 2;
                  c.blind_spot_center_rad = 0.5 * kPi;
                  c.blind_spot_width_rad = 4.0;
                }),
                "blind_spot_width_rad");
}

TEST(CameraOptions, EdgeValuesAreAccepted) {
  CameraOptions c;
  c.pixels = 1;
  c.azimuth_subrays = 1;
  c.elevation_samples = 1;
  c.noise_stddev = 0.0;
  c.blind_spot_width_rad = 0.0;
  EXPECT_NO_THROW(c.validate());
  c.elevation_min_rad = -1.5;
  c.elevation_max_rad = 1.5;
  EXPECT_NO_THROW(c.validate());
}

// ---------------------------------------------------------------- pixel layout

TEST(PanoramaRenderer, PixelCountOptionIsHonoured) {
  const Arena a = mixedArena();
  for (int pixels : {1, 36, 72, 144}) {
    CameraOptions c;
    c.pixels = pixels;
    const PanoramaRenderer r(a, c);
    const Snapshot s = r.render({0.1, 0.1, 0.3});
    ASSERT_EQ(s.size(), pixels);
    for (int n = 0; n < pixels; ++n) EXPECT_NEAR(r.pixelBearing(n), n * kTwoPi / pixels, 1e-15);
    EXPECT_THROW(r.pixelBearing(-1), InvalidArgument);
    EXPECT_THROW(r.pixelBearing(pixels), InvalidArgument);
  }
}

// ---------------------------------------------------------------- analytic scenes

// Off-centre robot in an empty 2 m × 2.4 m arena whose wall carries a 3-value stripe pattern.
// Expected: each sub-ray is intersected here with the four wall segments (corners listed from
// (−w/2, −h/2) counter-clockwise) to get the arc length, the stripe gives its reflectance, and the
// band sees only the wall (flatBandCamera), so pixel n = 255 · mean over its sub-rays.
TEST(PanoramaRenderer, AnalyticStripedWallGivesKnownPixels) {
  const double w = 2.0;
  const double h = 2.4;
  const double stripe = 0.25;
  const std::vector<double> values = {0.2, 0.8, 0.5};
  const Arena a = emptyArena(w, h, 0.3, striped(stripe, values));
  const Eigen::Vector2d corners[4] = {{-w / 2, -h / 2}, {w / 2, -h / 2}, {w / 2, h / 2}, {-w / 2, h / 2}};
  const Pose2 pose{0.1, -0.2, 0.3};
  const int configs[3][2] = {{72, 4}, {36, 3}, {144, 2}};
  for (const auto& cfg : configs) {
    const int pixels = cfg[0];
    const int subrays = cfg[1];
    const PanoramaRenderer r(a, flatBandCamera(pixels, subrays));
    const Snapshot s = r.render(pose);
    ASSERT_EQ(s.size(), pixels);
    for (int n = 0; n < pixels; ++n) {
      double sum = 0.0;
      for (int j = 0; j < subrays; ++j) {
        const double phi = pose.theta + subrayBearing(n, j, pixels, subrays);
        const Eigen::Vector2d d(std::cos(phi), std::sin(phi));
        double arc = -1.0;
        double side_start = 0.0;
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector2d c0 = corners[k];
          const Eigen::Vector2d e = corners[(k + 1) % 4] - c0;
          // pose + t·d = c0 + u·e  →  [d, −e]·(t, u) = c0 − pose
          const double det = d.x() * (-e.y()) - d.y() * (-e.x());
          if (std::abs(det) > 1e-12) {
            const Eigen::Vector2d rhs = c0 - pose.position();
            const double t = (rhs.x() * (-e.y()) - rhs.y() * (-e.x())) / det;
            const double u = (d.x() * rhs.y() - d.y() * rhs.x()) / det;
            if (t > 0.0 && u >= 0.0 && u < 1.0) arc = side_start + u * e.norm();
          }
          side_start += e.norm();
        }
        ASSERT_GE(arc, 0.0);
        sum += stripeAt(arc, stripe, values);
      }
      EXPECT_NEAR(s[n], 255.0 * sum / subrays, kTol) << "pixels " << pixels << ", pixel " << n;
    }
  }
}

// Twelve thin tall pillars (r = 4 cm) on a circle of radius 0.8 m around the robot, the first one
// patterned with two half-circumference stripes. A sub-ray at world angle φ hits pillar j (centre
// bearing φ_j) iff |δ| < asin(r/R), δ = φ − φ_j, at distance R·cos δ − √(r² − R²·sin² δ); otherwise
// it sees the wall. Pillars (0.3 m) and wall are taller than every ray of the flat band.
TEST(PanoramaRenderer, AnalyticPillarRingGivesKnownPixels) {
  const double ring = 0.8;
  const double radius = 0.04;
  const double wall_refl = 0.9;
  const std::vector<double> halves = {0.05, 0.65};
  Arena a = emptyArena(3.0, 3.0, 0.3, uniform(wall_refl));
  std::vector<double> bearing;
  std::vector<double> refl;
  for (int j = 0; j < 12; ++j) {
    bearing.push_back(wrapAngle(j * kTwoPi / 12 + 0.1));
    refl.push_back(j % 2 == 0 ? 0.1 : 0.3);
    const Eigen::Vector2d c = ring * Eigen::Vector2d(std::cos(bearing.back()), std::sin(bearing.back()));
    a.obstacles.push_back(makeCircleObstacle(c, radius, 0.3, j == 0 ? striped(kPi * radius, halves)
                                                                     : uniform(refl.back())));
  }
  validateArena(a, "ring");
  const double half_width = std::asin(radius / ring);
  const Pose2 pose{0.0, 0.0, 0.05};
  for (int pixels : {36, 72, 144}) {
    const int subrays = 4;
    const PanoramaRenderer r(a, flatBandCamera(pixels, subrays));
    const Snapshot s = r.render(pose);
    int pillar_pixels = 0;
    for (int n = 0; n < pixels; ++n) {
      double sum = 0.0;
      bool any = false;
      for (int k = 0; k < subrays; ++k) {
        const double phi = pose.theta + subrayBearing(n, k, pixels, subrays);
        double seen = wall_refl;
        for (int j = 0; j < 12; ++j) {
          const double delta = wrapAngle(phi - bearing[static_cast<std::size_t>(j)]);
          ASSERT_GT(std::abs(std::abs(delta) - half_width), 1e-6) << "sub-ray grazes a pillar";
          if (std::abs(delta) >= half_width) continue;
          any = true;
          if (j == 0) {
            const double t = ring * std::cos(delta) -
                             std::sqrt(radius * radius - ring * ring * std::sin(delta) * std::sin(delta));
            const Eigen::Vector2d q = t * Eigen::Vector2d(std::cos(phi), std::sin(phi)) -
                                      ring * Eigen::Vector2d(std::cos(bearing[0]), std::sin(bearing[0]));
            double psi = std::atan2(q.y(), q.x());
            if (psi < 0.0) psi += kTwoPi;
            seen = stripeAt(radius * psi, kPi * radius, halves);
          } else {
            seen = refl[static_cast<std::size_t>(j)];
          }
        }
        sum += seen;
      }
      if (any) ++pillar_pixels;
      EXPECT_NEAR(s[n], 255.0 * sum / subrays, kTol) << "pixels " << pixels << ", pixel " << n;
    }
    EXPECT_GE(pillar_pixels, 12);  // every pillar shows up somewhere
  }
}

// Centre of a 2 m square arena: the wall is at distance 1/max(|cos φ|, |sin φ|) ∈ [1, √2].
TEST(PanoramaRenderer, SkyAboveTheWallAndFloorBelow) {
  const Arena a = emptyArena(2.0, 2.0, 0.3, uniform(0.9));
  CameraOptions c;
  c.elevation_samples = 2;
  // Looking up 32.5° and 37.5°: ray height ≥ 0.09 + tan(32.5°)·1 = 0.73 > 0.3 at the wall → sky.
  c.elevation_min_rad = degToRad(30.0);
  c.elevation_max_rad = degToRad(40.0);
  for (double v : PanoramaRenderer(a, c).render({0, 0, 0}).values) EXPECT_NEAR(v, 255.0 * 0.6, kTol);
  // Looking down 32.5°..37.5°: the ray reaches the floor after ≤ 0.09/tan(32.5°) = 0.14 m → floor.
  c.elevation_min_rad = degToRad(-40.0);
  c.elevation_max_rad = degToRad(-30.0);
  for (double v : PanoramaRenderer(a, c).render({0, 0, 0}).values) EXPECT_NEAR(v, 255.0 * 0.35, kTol);
  // Samples at −20° (floor after 0.25 m) and +20° (0.09 + 0.364 > 0.3 at the wall): their mean.
  c.elevation_min_rad = degToRad(-40.0);
  c.elevation_max_rad = degToRad(40.0);
  for (double v : PanoramaRenderer(a, c).render({0, 0, 0}).values) {
    EXPECT_NEAR(v, 255.0 * (0.35 + 0.6) / 2.0, kTol);
  }
  // One sample at 11°: height 0.09 + 0.1944·d ≤ 0.3 iff d ≤ 1.080 m, i.e. within ~22° of an axis.
  // Pixel 0 (wall at 1.0005 m at most) sees the wall, pixel 9 (45°, wall at ≈ 1.41 m) the sky.
  c.elevation_samples = 1;
  c.elevation_min_rad = degToRad(10.0);
  c.elevation_max_rad = degToRad(12.0);
  const Snapshot s = PanoramaRenderer(a, c).render({0, 0, 0});
  for (int n : {0, 18, 36, 54}) EXPECT_NEAR(s[n], 255.0 * 0.9, kTol) << n;
  for (int n : {9, 27, 45, 63}) EXPECT_NEAR(s[n], 255.0 * 0.6, kTol) << n;
}

// The wall's top edge and foot at their elevations: one sub-ray along +x from the centre of a 2 m
// square meets the wall at exactly 1 m, so of 2000 elevation samples across [−20°, 30°] those below
// −atan(0.09) see the floor, those up to atan(0.3 − 0.09) the wall, the rest the sky. A 1 mm error
// in the height test moves about two samples (Δe = 0.025° ≈ 0.44 mm at 1 m).
TEST(PanoramaRenderer, WallTopAndFootAppearAtTheirElevations) {
  const Arena a = emptyArena(2.0, 2.0, 0.3, uniform(0.9));
  CameraOptions c;
  c.azimuth_subrays = 1;
  c.elevation_samples = 2000;
  c.elevation_min_rad = degToRad(-20.0);
  c.elevation_max_rad = degToRad(30.0);
  const double foot = -std::atan(0.09 / 1.0);
  const double top = std::atan((0.3 - 0.09) / 1.0);
  const double step = (c.elevation_max_rad - c.elevation_min_rad) / c.elevation_samples;
  double sum = 0.0;
  int floor_count = 0;
  int sky_count = 0;
  for (int k = 0; k < c.elevation_samples; ++k) {
    const double e = c.elevation_min_rad + (k + 0.5) * step;
    ASSERT_GT(std::min(std::abs(e - foot), std::abs(e - top)), 1e-9);
    const bool floor = e < foot;
    const bool sky = e > top;
    floor_count += floor;
    sky_count += sky;
    sum += floor ? 0.35 : sky ? 0.6 : 0.9;
  }
  ASSERT_GT(floor_count, 100);
  ASSERT_GT(sky_count, 100);
  EXPECT_NEAR(PanoramaRenderer(a, c).render({0, 0, 0})[0], 255.0 * sum / c.elevation_samples, kTol);
}

// A near low obstacle and a far tall one with the same bearing and angular size (asin(1/6) both):
// the near one (6 cm, below the 9 cm camera) fills only the bottom of the band, the far one all of it
// up to its top edge. Expected values from the ray height 0.09 + d·tan(e), see the comments.
TEST(PanoramaRenderer, NearLowAndFarTallObstaclesDifferInTheBand) {
  const Arena base = emptyArena(3.0, 3.0, 0.3, uniform(0.9));
  Arena near_low = base;
  near_low.obstacles.push_back(makeCircleObstacle({0.3, 0.0}, 0.05, 0.06, uniform(0.1)));
  Arena far_tall = base;
  far_tall.obstacles.push_back(makeCircleObstacle({1.2, 0.0}, 0.2, 0.3, uniform(0.1)));
  CameraOptions c;
  c.elevation_samples = 6;  // −7.5°, −2.5°, 2.5°, 7.5°, 12.5°, 17.5°
  c.elevation_min_rad = degToRad(-10.0);
  c.elevation_max_rad = degToRad(20.0);
  const Pose2 pose{0, 0, 0};
  // Pixel 0's sub-rays (±0.625°, ±1.875°) hit the near obstacle at 0.250–0.251 m: only −7.5° is low
  // enough (0.09 − 0.033 = 0.057 ≤ 0.06; −2.5° gives 0.079). Over it: wall at 1.5 m up to 7.5°
  // (0.09 + 0.197 = 0.287 ≤ 0.3), sky at 12.5° and 17.5°.  → (0.1 + 3·0.9 + 2·0.6)/6 = 4/6.
  const double near0 = PanoramaRenderer(near_low, c).render(pose)[0];
  EXPECT_NEAR(near0, 255.0 * 4.0 / 6.0, kTol);
  // The far one is hit at 1.000–1.004 m: −7.5° reaches the floor first (0.09 − 0.132 < 0), −2.5° …
  // 7.5° see it (0.046 … 0.222), 12.5° passes over it (0.312) and over the wall (0.42) → sky.
  // → (0.35 + 3·0.1 + 2·0.6)/6 = 1.85/6.
  const double far0 = PanoramaRenderer(far_tall, c).render(pose)[0];
  EXPECT_NEAR(far0, 255.0 * 1.85 / 6.0, kTol);
  // Single samples: at −7.5° the near one hides the floor that the far one lets through; at −2.5°
  // and 2.5° the ray passes over the near one to the wall but is stopped by the far one.
  c.elevation_samples = 1;
  c.elevation_min_rad = degToRad(-8.0);
  c.elevation_max_rad = degToRad(-7.0);
  EXPECT_NEAR(PanoramaRenderer(near_low, c).render(pose)[0], 25.5, kTol);
  EXPECT_NEAR(PanoramaRenderer(far_tall, c).render(pose)[0], 255.0 * 0.35, kTol);
  for (double e : {-2.5, 2.5}) {
    c.elevation_min_rad = degToRad(e - 0.5);
    c.elevation_max_rad = degToRad(e + 0.5);
    EXPECT_NEAR(PanoramaRenderer(near_low, c).render(pose)[0], 255.0 * 0.9, kTol) << e;
    EXPECT_NEAR(PanoramaRenderer(far_tall, c).render(pose)[0], 25.5, kTol) << e;
  }
}

// ---------------------------------------------------------------- rotation and frames

TEST(PanoramaRenderer, TurningLeftByKPixelsShiftsTheSnapshotToSmallerIndices) {
  const Arena a = mixedArena();
  for (int pixels : {36, 72}) {
    CameraOptions c;
    c.pixels = pixels;
    const PanoramaRenderer r(a, c);
    for (const Pose2& p : freePoses(a, 5, 7)) {
      const Snapshot s0 = r.render(p);
      for (int k : {1, 5, 17, pixels / 2, pixels - 1, -3, pixels + 2}) {
        const Pose2 turned{p.x, p.y, p.theta + k * kTwoPi / pixels};
        const Snapshot sk = r.render(turned);
        for (int n = 0; n < pixels; ++n) {
          const int m = ((n + k) % pixels + pixels) % pixels;
          ASSERT_NEAR(sk[n], s0[m], kTol) << "k " << k << ", pixel " << n;
        }
      }
    }
  }
}

TEST(PanoramaRenderer, PixelsFollowRep103) {
  // A dark pillar 30° to the left (positive y) of a robot facing +x lands in pixel 30°/5° = 6.
  Arena a = emptyArena(3.0, 3.0, 0.3, uniform(0.9));
  a.obstacles.push_back(
      makeCircleObstacle(0.8 * Eigen::Vector2d(std::cos(degToRad(30)), std::sin(degToRad(30))), 0.05, 0.3,
                         uniform(0.0)));
  const PanoramaRenderer r(a, flatBandCamera(72, 4));
  auto darkest = [](const Snapshot& s) {
    int best = 0;
    for (int n = 1; n < s.size(); ++n) {
      if (s[n] < s[best]) best = n;
    }
    return best;
  };
  EXPECT_EQ(darkest(r.render({0, 0, 0})), 6);
  EXPECT_NEAR(r.render({0, 0, 0})[6], 0.0, kTol);       // asin(0.05/0.8) = 3.6° covers pixel 6 fully
  EXPECT_EQ(darkest(r.render({0, 0, degToRad(10)})), 4);  // turned left: the pillar moves right
  EXPECT_EQ(darkest(r.render({0, 0, degToRad(-20)})), 10);
}

}  // namespace
}  // namespace vgn
