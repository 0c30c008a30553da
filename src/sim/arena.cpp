// Arena model: surfaces, obstacles and their geometry, and the validation shared with the file reader.
// File I/O is arena_io.cpp, the random generator arena_generator.cpp.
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
#include "view_graph_nav/core/yaml_params.h"

#include "arena_detail.h"

namespace vgn {
namespace arena_detail {


// Obstacles may touch the walls; this absorbs the rounding of centre ± half-size.
constexpr double kWallTolerance_m = 1e-9;
// A polygon edge shorter than this, or a corner whose sine is below kMinCornerSine, is degenerate.
constexpr double kMinEdge_m = 1e-6;
constexpr double kMinCornerSine = 1e-9;

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

std::string formatPoint(const Eigen::Vector2d& p) {
  return "(" + formatNumber(p.x()) + ", " + formatNumber(p.y()) + ")";
}

double signedArea(const std::vector<Eigen::Vector2d>& v) {
  double twice = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k) twice += cross(v[k], v[(k + 1) % v.size()]);
  return 0.5 * twice;
}

// Area centroid of a simple polygon (non-zero area).
Eigen::Vector2d polygonCentroid(const std::vector<Eigen::Vector2d>& v) {
  // Relative to the first vertex for accuracy.
  const Eigen::Vector2d o = v[0];
  double twice_area = 0.0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Eigen::Vector2d a = v[k] - o;
    const Eigen::Vector2d b = v[(k + 1) % v.size()] - o;
    const double c = cross(a, b);
    twice_area += c;
    sum += c * (a + b);
  }
  return o + sum / (3.0 * twice_area);
}

// Empty when the counter-clockwise vertex list is a convex, non-degenerate polygon with 3 to 8
// vertices; otherwise what is wrong ("expected ..., got ...").
std::string polygonProblem(const std::vector<Eigen::Vector2d>& v) {
  const int n = static_cast<int>(v.size());
  if (n < kMinPolygonVertices || n > kMaxPolygonVertices) {
    return "expected 3 to 8 vertices, got " + std::to_string(n);
  }
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(v[k].x()) || !std::isfinite(v[k].y())) {
      return "expected finite vertices, got " + formatPoint(v[k]) + " at vertex " + std::to_string(k);
    }
  }
  for (int k = 0; k < n; ++k) {
    if ((v[(k + 1) % n] - v[k]).norm() < kMinEdge_m) {
      return "expected a non-degenerate polygon, got a repeated vertex " + formatPoint(v[k]) + " at vertex " +
             std::to_string(k);
    }
  }
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d a = v[k] - v[(k + n - 1) % n];
    const Eigen::Vector2d b = v[(k + 1) % n] - v[k];
    if (std::abs(cross(a, b)) <= kMinCornerSine * a.norm() * b.norm()) {
      return "expected a non-degenerate polygon, got collinear vertices around vertex " + std::to_string(k);
    }
  }
  double total_turn = 0.0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d a = v[k] - v[(k + n - 1) % n];
    const Eigen::Vector2d b = v[(k + 1) % n] - v[k];
    if (cross(a, b) < 0.0) {
      return "expected a convex polygon with counter-clockwise vertices, got a non-convex corner at vertex " +
             std::to_string(k);
    }
    total_turn += std::atan2(cross(a, b), a.dot(b));
  }
  // All left turns but winding more than once (a pentagram) is self-intersecting.
  if (total_turn > kTwoPi + 1e-6) return "expected a convex polygon, got a self-intersecting outline";
  return "";
}

// Distance from p to a convex counter-clockwise polygon (0 inside).
double pointPolygonDistance(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& v) {
  bool inside = true;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Eigen::Vector2d& a = v[k];
    const Eigen::Vector2d e = v[(k + 1) % v.size()] - a;
    if (cross(e, p - a) < 0.0) inside = false;
    const double s = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + s * e - p).norm());
  }
  return inside ? 0.0 : best;
}

// Whether two convex polygons overlap or touch (separating axis test).
bool polygonsIntersect(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  for (int pass = 0; pass < 2; ++pass) {
    const std::vector<Eigen::Vector2d>& p = pass == 0 ? a : b;
    for (std::size_t k = 0; k < p.size(); ++k) {
      const Eigen::Vector2d e = p[(k + 1) % p.size()] - p[k];
      const Eigen::Vector2d axis(e.y(), -e.x());
      double a_min = std::numeric_limits<double>::infinity(), a_max = -a_min;
      double b_min = a_min, b_max = -a_min;
      for (const auto& q : a) {
        a_min = std::min(a_min, axis.dot(q));
        a_max = std::max(a_max, axis.dot(q));
      }
      for (const auto& q : b) {
        b_min = std::min(b_min, axis.dot(q));
        b_max = std::max(b_max, axis.dot(q));
      }
      if (a_max < b_min || b_max < a_min) return false;
    }
  }
  return true;
}

// Gap between two obstacles (0 when they overlap).
double obstacleGap(const Obstacle& a, const Obstacle& b) {
  const bool a_circle = a.shape == ObstacleShape::kCircle;
  const bool b_circle = b.shape == ObstacleShape::kCircle;
  if (a_circle && b_circle) return std::max(0.0, (a.center_m - b.center_m).norm() - a.radius_m - b.radius_m);
  if (a_circle) return std::max(0.0, pointPolygonDistance(a.center_m, b.vertices_m) - a.radius_m);
  if (b_circle) return std::max(0.0, pointPolygonDistance(b.center_m, a.vertices_m) - b.radius_m);
  if (polygonsIntersect(a.vertices_m, b.vertices_m)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : a.vertices_m) best = std::min(best, pointPolygonDistance(p, b.vertices_m));
  for (const auto& p : b.vertices_m) best = std::min(best, pointPolygonDistance(p, a.vertices_m));
  return best;
}

// Axis-aligned extent of an obstacle: (min corner, max corner).
std::pair<Eigen::Vector2d, Eigen::Vector2d> obstacleExtent(const Obstacle& o) {
  if (o.shape == ObstacleShape::kCircle) {
    const Eigen::Vector2d r(o.radius_m, o.radius_m);
    return {o.center_m - r, o.center_m + r};
  }
  Eigen::Vector2d lo = o.vertices_m.front(), hi = o.vertices_m.front();
  for (const auto& v : o.vertices_m) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return {lo, hi};
}

std::string fileStem(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::size_t dot = base.find_last_of('.');
  if (dot != std::string::npos && dot > 0) base = base.substr(0, dot);
  return base.empty() ? "arena" : base;
}

// ------------------------------------------------------------------------------------------------
// Validation shared by parseArena (which knows line numbers) and validateArena.

void checkUnit(const std::string& source, const std::string& key, double value, int line = -1) {
  if (!(value >= 0.0 && value <= 1.0)) {
    throwConfigError(source, key, "a number in [0, 1]", formatNumber(value), line);
  }
}

void checkPositive(const std::string& source, const std::string& key, double value, int line = -1) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throwConfigError(source, key, "a positive number", formatNumber(value), line);
  }
}

void checkFinite(const std::string& source, const std::string& key, double value, int line = -1) {
  if (!std::isfinite(value)) throwConfigError(source, key, "a finite number", formatNumber(value), line);
}

void checkSurface(const std::string& source, const std::string& key, const Surface& s, int line = -1) {
  if (!s.patterned()) {
    checkUnit(source, key + ".reflectance", s.reflectance, line);
    return;
  }
  checkPositive(source, key + ".pattern.stripe_width_m", s.stripe_width_m, line);
  for (std::size_t k = 0; k < s.stripes.size(); ++k) {
    checkUnit(source, key + ".pattern.reflectances[" + std::to_string(k) + "]", s.stripes[k], line);
  }
}

void validateImpl(const Arena& arena, const std::string& source, double robot_radius_m,
                  const std::vector<int>& obstacle_lines, int start_line) {
  if (!(std::isfinite(robot_radius_m) && robot_radius_m >= 0.0)) {
    throw InvalidArgument("validateArena: robot_radius_m: expected a non-negative number, got " +
                          formatNumber(robot_radius_m));
  }
  checkPositive(source, "size_m[0]", arena.width_m);
  checkPositive(source, "size_m[1]", arena.height_m);
  checkPositive(source, "wall.height_m", arena.wall_height_m);
  checkSurface(source, "wall", arena.wall);
  checkUnit(source, "floor_reflectance", arena.floor_reflectance);
  checkUnit(source, "sky_reflectance", arena.sky_reflectance);
  checkFinite(source, "start.x_m", arena.start.x, start_line);
  checkFinite(source, "start.y_m", arena.start.y, start_line);
  checkFinite(source, "start.theta_rad", arena.start.theta, start_line);

  const double hw = 0.5 * arena.width_m + kWallTolerance_m;
  const double hh = 0.5 * arena.height_m + kWallTolerance_m;
  for (std::size_t i = 0; i < arena.obstacles.size(); ++i) {
    const Obstacle& o = arena.obstacles[i];
    const std::string key = "obstacles[" + std::to_string(i) + "]";
    const int line = i < obstacle_lines.size() ? obstacle_lines[i] : -1;  // 1-based
    checkFinite(source, key + ".center_m[0]", o.center_m.x(), line);
    checkFinite(source, key + ".center_m[1]", o.center_m.y(), line);
    checkPositive(source, key + ".height_m", o.height_m, line);
    checkSurface(source, key, o.surface, line);
    switch (o.shape) {
      case ObstacleShape::kCircle:
        checkPositive(source, key + ".radius_m", o.radius_m, line);
        break;
      case ObstacleShape::kBox: {
        checkPositive(source, key + ".size_m[0]", o.size_m.x(), line);
        checkPositive(source, key + ".size_m[1]", o.size_m.y(), line);
        checkFinite(source, key + ".yaw_rad", o.yaw_rad, line);
        const Obstacle expected = makeBoxObstacle(o.center_m, o.size_m, o.yaw_rad, o.height_m, o.surface);
        if (o.vertices_m != expected.vertices_m) {
          throwConfigError(source, key + ".vertices_m", "the 4 box corners computed from centre, size and yaw",
                           std::to_string(o.vertices_m.size()) + " other vertices", line);
        }
        break;
      }
      case ObstacleShape::kPolygon: {
        const std::string problem = polygonProblem(o.vertices_m);
        if (!problem.empty()) {
          // polygonProblem says "expected WHAT, got WHY".
          const std::size_t what = std::string("expected ").size();
          const std::size_t split = problem.find(", got ");
          throwConfigError(source, key + ".vertices_m", problem.substr(what, split - what), problem.substr(split + 6),
                           line);
        }
        break;
      }
      default:
        throwConfigError(source, key + ".type", "circle, box or polygon", std::to_string(static_cast<int>(o.shape)),
                         line);
    }
    const auto extent = obstacleExtent(o);
    const Eigen::Vector2d& lo = extent.first;
    const Eigen::Vector2d& hi = extent.second;
    if (lo.x() < -hw || hi.x() > hw || lo.y() < -hh || hi.y() > hh) {
      const Eigen::Vector2d worst(std::abs(lo.x()) > std::abs(hi.x()) ? lo.x() : hi.x(),
                                  std::abs(lo.y()) > std::abs(hi.y()) ? lo.y() : hi.y());
      throwConfigError(source, key,
                       "an obstacle inside the walls (|x| <= " + formatNumber(0.5 * arena.width_m) +
                           ", |y| <= " + formatNumber(0.5 * arena.height_m) + ")",
                       "one reaching " + formatPoint(worst), line);
    }
  }

  const Eigen::Vector2d start = arena.start.position();
  if (!arena.containsWithMargin(start, robot_radius_m)) {
    throwConfigError(source, "start",
                     "a position at least the robot radius " + formatNumber(robot_radius_m) + " m inside the walls",
                     formatPoint(start), start_line);
  }
  for (std::size_t i = 0; i < arena.obstacles.size(); ++i) {
    if (arena.obstacles[i].overlapsDisc(start, robot_radius_m)) {
      throwConfigError(source, "start",
                       "a position whose robot disc (radius " + formatNumber(robot_radius_m) + " m) is free of obstacles",
                       formatPoint(start) + " overlapping obstacles[" + std::to_string(i) + "]", start_line);
    }
  }
}

}  // namespace arena_detail

using namespace arena_detail;


// ------------------------------------------------------------------------------------------------

double Surface::reflectanceAt(double arc_length_m) const {
  if (stripes.empty()) return reflectance;
  if (!(stripe_width_m > 0.0)) return stripes.front();
  const double q = std::floor(arc_length_m / stripe_width_m + 1e-9);
  if (!std::isfinite(q)) return stripes.front();
  double k = std::fmod(q, static_cast<double>(stripes.size()));
  if (k < 0.0) k += static_cast<double>(stripes.size());
  const std::size_t index = std::min(static_cast<std::size_t>(k), stripes.size() - 1);
  return stripes[index];
}

bool operator==(const Surface& a, const Surface& b) {
  if (a.patterned() != b.patterned()) return false;
  if (!a.patterned()) return a.reflectance == b.reflectance;
  return a.stripe_width_m == b.stripe_width_m && a.stripes == b.stripes;
}

bool Obstacle::overlapsDisc(const Eigen::Vector2d& p, double radius) const {
  if (shape == ObstacleShape::kCircle) return (p - center_m).norm() < radius_m + radius;
  return pointPolygonDistance(p, vertices_m) < radius;
}

double Obstacle::boundingRadius() const {
  if (shape == ObstacleShape::kCircle) return radius_m;
  double r = 0.0;
  for (const auto& v : vertices_m) r = std::max(r, (v - center_m).norm());
  return r;
}

double Obstacle::perimeter() const {
  if (shape == ObstacleShape::kCircle) return kTwoPi * radius_m;
  double length = 0.0;
  for (std::size_t k = 0; k < vertices_m.size(); ++k) {
    length += (vertices_m[(k + 1) % vertices_m.size()] - vertices_m[k]).norm();
  }
  return length;
}

bool operator==(const Obstacle& a, const Obstacle& b) {
  return a.shape == b.shape && a.center_m == b.center_m && a.radius_m == b.radius_m && a.size_m == b.size_m &&
         a.yaw_rad == b.yaw_rad && a.vertices_m == b.vertices_m && a.height_m == b.height_m &&
         a.surface == b.surface;
}

Obstacle makeCircleObstacle(const Eigen::Vector2d& center_m, double radius_m, double height_m,
                            const Surface& surface) {
  Obstacle o;
  o.shape = ObstacleShape::kCircle;
  o.center_m = center_m;
  o.radius_m = radius_m;
  o.height_m = height_m;
  o.surface = surface;
  return o;
}

Obstacle makeBoxObstacle(const Eigen::Vector2d& center_m, const Eigen::Vector2d& size_m, double yaw_rad,
                         double height_m, const Surface& surface) {
  Obstacle o;
  o.shape = ObstacleShape::kBox;
  o.center_m = center_m;
  o.size_m = size_m;
  o.yaw_rad = yaw_rad;
  o.height_m = height_m;
  o.surface = surface;
  const Eigen::Matrix2d r = rotation(yaw_rad);
  const double hx = 0.5 * size_m.x();
  const double hy = 0.5 * size_m.y();
  // Counter-clockwise from the box frame's (−w/2, −h/2) corner.
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(-hx, -hy), Eigen::Vector2d(hx, -hy),
                                        Eigen::Vector2d(hx, hy), Eigen::Vector2d(-hx, hy)}) {
    o.vertices_m.push_back(center_m + r * corner);
  }
  return o;
}

Obstacle makePolygonObstacle(const std::vector<Eigen::Vector2d>& vertices_m, double height_m,
                             const Surface& surface) {
  std::vector<Eigen::Vector2d> v = vertices_m;
  if (v.size() >= 3 && signedArea(v) < 0.0) std::reverse(v.begin() + 1, v.end());  // keeps v[0] first
  const std::string problem = polygonProblem(v);
  if (!problem.empty()) throw InvalidArgument("makePolygonObstacle: " + problem);
  Obstacle o;
  o.shape = ObstacleShape::kPolygon;
  o.vertices_m = v;
  o.center_m = polygonCentroid(v);
  o.height_m = height_m;
  o.surface = surface;
  return o;
}

bool Arena::containsWithMargin(const Eigen::Vector2d& p, double margin) const {
  return std::abs(p.x()) <= 0.5 * width_m - margin && std::abs(p.y()) <= 0.5 * height_m - margin;
}

bool Arena::discIsFree(const Eigen::Vector2d& p, double radius) const {
  if (!containsWithMargin(p, radius)) return false;
  for (const auto& o : obstacles) {
    if (o.overlapsDisc(p, radius)) return false;
  }
  return true;
}

bool operator==(const Arena& a, const Arena& b) {
  return a.name == b.name && a.width_m == b.width_m && a.height_m == b.height_m &&
         a.wall_height_m == b.wall_height_m && a.wall == b.wall &&
         a.floor_reflectance == b.floor_reflectance &&
         a.sky_reflectance == b.sky_reflectance && a.start.x == b.start.x && a.start.y == b.start.y &&
         a.start.theta == b.start.theta && a.obstacles == b.obstacles;
}

void validateArena(const Arena& arena, const std::string& source, double robot_radius_m) {
  validateImpl(arena, source, robot_radius_m, {}, -1);
}

}  // namespace vgn
