// Scenes and helpers shared by the renderer's tests (test_panorama_renderer, test_panorama_renderer_paths):
// arenas with uniform and striped surfaces, a camera whose band sees only walls, the specified sub-ray
// bearings, and seeded free poses.
#pragma once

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
namespace panorama_test {

constexpr double kTol = 1e-9;

inline Surface uniform(double r) {
  Surface s;
  s.reflectance = r;
  return s;
}

inline Surface striped(double width, const std::vector<double>& values) {
  Surface s;
  s.stripe_width_m = width;
  s.stripes = values;
  return s;
}

inline Arena emptyArena(double width, double height, double wall_height, const Surface& wall) {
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
inline CameraOptions flatBandCamera(int pixels, int azimuth_subrays) {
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
inline double subrayBearing(int n, int j, int pixels, int subrays) {
  const double w = kTwoPi / pixels;
  return n * w + ((j + 0.5) / subrays - 0.5) * w;
}

// Stripe reflectance at an arc length, computed here from the definition (stripe k = [k·w, (k+1)·w)),
// asserting that the point is not within 1e-6 m of a stripe border so the expectation is well posed.
inline double stripeAt(double arc, double width, const std::vector<double>& values) {
  const double k = std::floor(arc / width);
  const double to_border = std::min(arc - k * width, (k + 1) * width - arc);
  EXPECT_GT(to_border, 1e-6) << "test scene has a sub-ray on a stripe border at arc " << arc;
  const int n = static_cast<int>(values.size());
  const int idx = ((static_cast<int>(k) % n) + n) % n;
  return values[static_cast<std::size_t>(idx)];
}

// Arena with circles, boxes and polygons, uniform and patterned, used for the generic properties.
inline Arena mixedArena() {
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
inline std::vector<Pose2> freePoses(const Arena& a, int count, std::uint64_t seed) {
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

}  // namespace panorama_test
}  // namespace vgn
