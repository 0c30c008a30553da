// Seeded random arena generation.
#include "view_graph_nav/sim/arena.h"


#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <utility>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/number_format.h"
#include "view_graph_nav/core/random.h"

#include "arena_detail.h"

namespace vgn {

using namespace arena_detail;

// ------------------------------------------------------------------------------------------------
// Generation by rejection sampling (§5.2: randomly placed obstacles of different size, reflectance and
// shape).

namespace {

void requireOption(bool ok, const std::string& what) {
  if (!ok) throw InvalidArgument("generateArena: " + what);
}

void checkOptions(const ArenaGeneratorOptions& opt) {
  auto finite = [](double v) { return std::isfinite(v); };
  requireOption(finite(opt.width_m) && opt.width_m > 0.0 && finite(opt.height_m) && opt.height_m > 0.0,
                "width_m, height_m: expected positive numbers, got " + formatNumber(opt.width_m) + ", " +
                    formatNumber(opt.height_m));
  requireOption(finite(opt.wall_height_m) && opt.wall_height_m > 0.0,
                "wall_height_m: expected a positive number, got " + formatNumber(opt.wall_height_m));
  requireOption(opt.wall_reflectance >= 0.0 && opt.wall_reflectance <= 1.0,
                "wall_reflectance: expected a reflectance in [0, 1], got " +
                    formatNumber(opt.wall_reflectance));
  requireOption(opt.min_obstacles >= 0 && opt.min_obstacles <= opt.max_obstacles,
                "min_obstacles, max_obstacles: expected 0 <= min <= max, got " +
                    std::to_string(opt.min_obstacles) + ", " + std::to_string(opt.max_obstacles));
  requireOption(finite(opt.min_size_m) && finite(opt.max_size_m) && opt.min_size_m > 0.0 &&
                    opt.min_size_m <= opt.max_size_m,
                "min_size_m, max_size_m: expected 0 < min <= max, got " + formatNumber(opt.min_size_m) +
                    ", " + formatNumber(opt.max_size_m));
  requireOption(finite(opt.min_height_m) && finite(opt.max_height_m) && opt.min_height_m > 0.0 &&
                    opt.min_height_m <= opt.max_height_m,
                "min_height_m, max_height_m: expected 0 < min <= max, got " + formatNumber(opt.min_height_m) +
                    ", " + formatNumber(opt.max_height_m));
  requireOption(opt.min_reflectance >= 0.0 && opt.min_reflectance <= opt.max_reflectance &&
                    opt.max_reflectance <= 1.0,
                "min_reflectance, max_reflectance: expected 0 <= min <= max <= 1, got " +
                    formatNumber(opt.min_reflectance) + ", " + formatNumber(opt.max_reflectance));
  requireOption(opt.patterned_fraction >= 0.0 && opt.patterned_fraction <= 1.0,
                "patterned_fraction: expected a number in [0, 1], got " +
                    formatNumber(opt.patterned_fraction));
  requireOption(finite(opt.min_clearance_m) && opt.min_clearance_m >= 0.0,
                "min_clearance_m: expected a non-negative number, got " + formatNumber(opt.min_clearance_m));
  requireOption(finite(opt.start_free_radius_m) && opt.start_free_radius_m >= 0.0,
                "start_free_radius_m: expected a non-negative number, got " +
                    formatNumber(opt.start_free_radius_m));
  requireOption(finite(opt.start.x) && finite(opt.start.y) && finite(opt.start.theta),
                "start: expected a finite pose");
  const double free_radius = std::max(opt.start_free_radius_m, kDefaultRobotRadius_m);
  requireOption(std::abs(opt.start.x) <= 0.5 * opt.width_m - free_radius &&
                    std::abs(opt.start.y) <= 0.5 * opt.height_m - free_radius,
                "start: expected a position at least " + formatNumber(free_radius) +
                    " m inside the walls, got " + formatPoint(opt.start.position()));
  requireOption(opt.max_size_m + 2.0 * opt.min_clearance_m < std::min(opt.width_m, opt.height_m),
                "max_size_m + 2 min_clearance_m: expected less than the arena's smaller side " +
                    formatNumber(std::min(opt.width_m, opt.height_m)) + ", got " +
                    formatNumber(opt.max_size_m + 2.0 * opt.min_clearance_m));
}

// A convex polygon of 5 to 8 vertices around the origin: points on an ellipse with angular and radial
// jitter, rotated; its diameter lies in [min_size, max_size].
std::vector<Eigen::Vector2d> randomConvexPolygon(Random& rng, double min_size, double max_size) {
  for (int attempt = 0;; ++attempt) {
    const int n = rng.uniformInt(5, kMaxPolygonVertices);
    const double a = 0.5 * rng.uniform(min_size, max_size);
    const double b = 0.5 * rng.uniform(min_size, max_size);
    const double yaw = rng.uniform(-kPi, kPi);
    const double spacing = kTwoPi / n;
    const bool jitter = attempt < 100;  // a regular ellipse polygon is always convex
    const Eigen::Matrix2d r = rotation(yaw);
    std::vector<Eigen::Vector2d> v;
    for (int k = 0; k < n; ++k) {
      const double t = k * spacing + (jitter ? rng.uniform(-0.25, 0.25) * spacing : 0.0);
      const double s = jitter ? rng.uniform(0.85, 1.0) : 1.0;
      v.push_back(r * Eigen::Vector2d(a * s * std::cos(t), b * s * std::sin(t)));
    }
    double diameter = 0.0;
    for (const auto& p : v) {
      for (const auto& q : v) diameter = std::max(diameter, (p - q).norm());
    }
    if (polygonProblem(v).empty() && (diameter >= min_size || !jitter) && diameter <= max_size) return v;
  }
}

Surface randomSurface(Random& rng, const ArenaGeneratorOptions& opt, bool patterned, double perimeter) {
  Surface s;
  s.reflectance = rng.uniform(opt.min_reflectance, std::nextafter(opt.max_reflectance, 2.0));
  s.reflectance = std::min(s.reflectance, opt.max_reflectance);
  if (!patterned) return s;
  const int count = rng.uniformInt(2, 4);
  for (int k = 0; k < count; ++k) {
    double value = s.reflectance;
    // Neighbouring stripes differ visibly when the range allows it.
    for (int attempt = 0; attempt < 20; ++attempt) {
      value = std::min(rng.uniform(opt.min_reflectance, std::nextafter(opt.max_reflectance, 2.0)),
                       opt.max_reflectance);
      if (k == 0 || std::abs(value - s.stripes.back()) >= 0.2) break;
    }
    s.stripes.push_back(value);
  }
  // A whole number of pattern cycles around the outline, so that the stripes have no seam.
  const int cycles = rng.uniformInt(1, 4);
  s.stripe_width_m = perimeter / (cycles * count);
  s.reflectance = 0.5;
  return s;
}

}  // namespace

Arena generateArena(const ArenaGeneratorOptions& options, std::uint64_t seed) {
  checkOptions(options);
  constexpr int kTriesPerObstacle = 2000;
  Random rng(seed);
  Arena arena;
  arena.name = options.name;
  arena.width_m = options.width_m;
  arena.height_m = options.height_m;
  arena.wall_height_m = options.wall_height_m;
  arena.wall.reflectance = options.wall_reflectance;
  arena.start = options.start;

  const int count = rng.uniformInt(options.min_obstacles, options.max_obstacles);
  const int patterned = static_cast<int>(std::lround(options.patterned_fraction * count));
  const double start_free = std::max(options.start_free_radius_m, kDefaultRobotRadius_m);
  const double hw = 0.5 * options.width_m - options.min_clearance_m;
  const double hh = 0.5 * options.height_m - options.min_clearance_m;
  const Eigen::Vector2d start = options.start.position();

  for (int i = 0; i < count; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < kTriesPerObstacle && !placed; ++attempt) {
      // The shape around the origin first, then a position that keeps it inside the clearance band.
      const int kind = rng.uniformInt(0, 2);
      const double height = rng.uniform(options.min_height_m, options.max_height_m);
      Obstacle shape;
      if (kind == 0) {
        const double diameter = rng.uniform(options.min_size_m, options.max_size_m);
        shape = makeCircleObstacle(Eigen::Vector2d::Zero(), 0.5 * diameter, height, Surface());
      } else if (kind == 1) {
        const Eigen::Vector2d size(rng.uniform(options.min_size_m, options.max_size_m),
                                   rng.uniform(options.min_size_m, options.max_size_m));
        shape = makeBoxObstacle(Eigen::Vector2d::Zero(), size, rng.uniform(-kPi, kPi), height, Surface());
      } else {
        shape = makePolygonObstacle(randomConvexPolygon(rng, options.min_size_m, options.max_size_m), height,
                                    Surface());
      }
      const auto extent = obstacleExtent(shape);
      const double x_lo = -hw - extent.first.x(), x_hi = hw - extent.second.x();
      const double y_lo = -hh - extent.first.y(), y_hi = hh - extent.second.y();
      if (!(x_lo < x_hi && y_lo < y_hi)) continue;
      const Eigen::Vector2d offset(rng.uniform(x_lo, x_hi), rng.uniform(y_lo, y_hi));
      Obstacle o;
      if (kind == 0) {
        o = makeCircleObstacle(offset, shape.radius_m, height, Surface());
      } else if (kind == 1) {
        o = makeBoxObstacle(offset, shape.size_m, shape.yaw_rad, height, Surface());
      } else {
        std::vector<Eigen::Vector2d> v = shape.vertices_m;
        for (auto& p : v) p += offset;
        o = makePolygonObstacle(v, height, Surface());
      }
      const auto placed_extent = obstacleExtent(o);
      if (placed_extent.first.x() < -hw || placed_extent.second.x() > hw || placed_extent.first.y() < -hh ||
          placed_extent.second.y() > hh) {
        continue;
      }
      if (o.overlapsDisc(start, start_free)) continue;
      bool clear = true;
      for (const Obstacle& other : arena.obstacles) {
        if (obstacleGap(o, other) < options.min_clearance_m) {
          clear = false;
          break;
        }
      }
      if (!clear) continue;
      o.surface = randomSurface(rng, options, i < patterned, o.perimeter());
      arena.obstacles.push_back(o);
      placed = true;
    }
    if (!placed) {
      throw InvalidArgument("generateArena: could not place obstacle " + std::to_string(i + 1) + " of " +
                            std::to_string(count) + " after " + std::to_string(kTriesPerObstacle) +
                            " tries (arena too small or min_clearance_m too large)");
    }
  }
  try {
    validateArena(arena, "generateArena");
  } catch (const ConfigError& e) {
    throw InvalidArgument(std::string("generateArena produced an invalid arena: ") + e.what());
  }
  return arena;
}

}  // namespace vgn
