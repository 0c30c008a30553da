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

namespace vgn {
namespace {

constexpr double kTol = 1e-9;

Surface uniform(double r) {
  Surface s;
  s.reflectance = r;
  return s;
}

Surface striped(double width, const std::vector<double>& values) {
  Surface s;
  s.stripe_width_m = width;
  s.stripes = values;
  return s;
}

Arena emptyArena(double width, double height, double wall_height, const Surface& wall) {
  Arena a;
  a.name = "test";
  a.width_m = width;
  a.height_m = height;
  a.wall_height_m = wall_height;
  a.wall = wall;
  a.floor_reflectance = 0.35;
  a.sky_reflectance = 0.6;
  return a;
}

// A camera whose whole elevation band sees every surface at most ~2.2 m away as long as it is at least
// 0.17 m tall: tan(2°)·2.2 m < 0.08 m, so ray heights stay in [0.09 − 0.08, 0.09 + 0.08].
CameraOptions flatBandCamera(int pixels, int azimuth_subrays) {
  CameraOptions c;
  c.pixels = pixels;
  c.azimuth_subrays = azimuth_subrays;
  c.elevation_samples = 3;
  c.height_m = 0.09;
  c.elevation_min_rad = degToRad(-2.0);
  c.elevation_max_rad = degToRad(2.0);
  return c;
}

// Robot-frame bearing of sub-ray j of pixel n, as specified: pixel centre n·2π/N, sub-rays at the
// centres of A equal parts of the pixel's width.
double subrayBearing(int n, int j, int pixels, int subrays) {
  const double w = kTwoPi / pixels;
  return n * w + ((j + 0.5) / subrays - 0.5) * w;
}

// Stripe reflectance at an arc length, computed here from the definition (stripe k = [k·w, (k+1)·w)),
// asserting that the point is not within 1e-6 m of a stripe border so the expectation is well posed.
double stripeAt(double arc, double width, const std::vector<double>& values) {
  const double k = std::floor(arc / width);
  const double to_border = std::min(arc - k * width, (k + 1) * width - arc);
  EXPECT_GT(to_border, 1e-6) << "test scene has a sub-ray on a stripe border at arc " << arc;
  const int n = static_cast<int>(values.size());
  const int idx = ((static_cast<int>(k) % n) + n) % n;
  return values[static_cast<std::size_t>(idx)];
}

// Arena with circles, boxes and polygons, uniform and patterned, used for the generic properties.
Arena mixedArena() {
  Arena a = emptyArena(3.0, 3.0, 0.3, striped(0.1, {0.9, 0.7, 0.8}));
  a.obstacles.push_back(makeCircleObstacle({0.6, 0.3}, 0.08, 0.05, uniform(0.2)));
  a.obstacles.push_back(makeCircleObstacle({-0.7, 0.5}, 0.12, 0.25, striped(0.03, {0.1, 0.5})));
  a.obstacles.push_back(makeCircleObstacle({0.2, -0.9}, 0.05, 0.3, uniform(0.8)));
  a.obstacles.push_back(makeBoxObstacle({1.0, -0.4}, {0.2, 0.1}, 0.4, 0.15, striped(0.04, {0.3, 0.6, 0.1})));
  a.obstacles.push_back(makeBoxObstacle({-0.3, -0.5}, {0.1, 0.3}, -0.2, 0.08, uniform(0.4)));
  a.obstacles.push_back(makeBoxObstacle({-1.1, -1.0}, {0.25, 0.25}, 0.0, 0.3, uniform(0.15)));
  a.obstacles.push_back(
      makePolygonObstacle({{0.9, 0.9}, {1.1, 0.95}, {1.0, 1.15}}, 0.2, striped(0.05, {0.25, 0.75})));
  a.obstacles.push_back(
      makePolygonObstacle({{-0.2, 0.9}, {0.0, 0.8}, {0.15, 0.95}, {0.05, 1.1}, {-0.15, 1.05}}, 0.1,
                          uniform(0.55)));
  validateArena(a, "mixedArena");
  return a;
}

// Seeded free poses (a disc of 3 cm around the camera free of obstacles and walls).
std::vector<Pose2> freePoses(const Arena& a, int count, std::uint64_t seed) {
  Random rng(seed);
  std::vector<Pose2> poses;
  while (static_cast<int>(poses.size()) < count) {
    const Eigen::Vector2d p(rng.uniform(-0.5 * a.width_m, 0.5 * a.width_m),
                            rng.uniform(-0.5 * a.height_m, 0.5 * a.height_m));
    if (!a.discIsFree(p, 0.03)) continue;
    poses.push_back({p.x(), p.y(), rng.uniform(-kPi, kPi)});
  }
  return poses;
}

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
