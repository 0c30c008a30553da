// Arena description: YAML parsing with one-line errors, validation, serialisation and seeded random
// generation (the paper's §5.2 arena: 9 m², white wall, randomly placed obstacles of different size,
// reflectance and shape).
#include "view_graph_nav/sim/arena.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"

namespace vgn {
namespace {

constexpr const char* kFormat = "view_graph_nav/arena";
constexpr int kVersion = 1;
constexpr int kMinPolygonVertices = 3;
constexpr int kMaxPolygonVertices = 8;  // Box2D's b2_maxPolygonVertices
// Obstacles may touch the walls; this absorbs the rounding of centre ± half-size.
constexpr double kWallTolerance_m = 1e-9;
// A polygon edge shorter than this, or a corner whose sine is below kMinCornerSine, is degenerate.
constexpr double kMinEdge_m = 1e-6;
constexpr double kMinCornerSine = 1e-9;

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Shortest decimal text that reads back to exactly the same double.
std::string formatDouble(double v) {
  char buf[40];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string formatPoint(const Eigen::Vector2d& p) {
  return "(" + formatDouble(p.x()) + ", " + formatDouble(p.y()) + ")";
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

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& expected,
                       const std::string& got, int line = -1) {
  std::string message = source + ": " + key + ": " + expected + ", got " + got;
  if (line >= 0) message += " (line " + std::to_string(line + 1) + ")";
  throw ConfigError(message);
}

void checkUnit(const std::string& source, const std::string& key, double value, int line = -1) {
  if (!(value >= 0.0 && value <= 1.0)) {
    fail(source, key, "expected a reflectance in [0, 1]", formatDouble(value), line);
  }
}

void checkPositive(const std::string& source, const std::string& key, double value, int line = -1) {
  if (!(std::isfinite(value) && value > 0.0)) {
    fail(source, key, "expected a positive number", formatDouble(value), line);
  }
}

void checkFinite(const std::string& source, const std::string& key, double value, int line = -1) {
  if (!std::isfinite(value)) fail(source, key, "expected a finite number", formatDouble(value), line);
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
                          formatDouble(robot_radius_m));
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
    const int line = i < obstacle_lines.size() ? obstacle_lines[i] : -1;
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
          fail(source, key + ".vertices_m", "expected the 4 box corners computed from centre, size and yaw",
               std::to_string(o.vertices_m.size()) + " other vertices", line);
        }
        break;
      }
      case ObstacleShape::kPolygon: {
        const std::string problem = polygonProblem(o.vertices_m);
        if (!problem.empty()) {
          const std::size_t split = problem.find(", got ");
          fail(source, key + ".vertices_m", problem.substr(0, split), problem.substr(split + 6), line);
        }
        break;
      }
      default:
        fail(source, key + ".type", "expected circle, box or polygon",
             std::to_string(static_cast<int>(o.shape)), line);
    }
    const auto extent = obstacleExtent(o);
    const Eigen::Vector2d& lo = extent.first;
    const Eigen::Vector2d& hi = extent.second;
    if (lo.x() < -hw || hi.x() > hw || lo.y() < -hh || hi.y() > hh) {
      const Eigen::Vector2d worst(std::abs(lo.x()) > std::abs(hi.x()) ? lo.x() : hi.x(),
                                  std::abs(lo.y()) > std::abs(hi.y()) ? lo.y() : hi.y());
      fail(source, key,
           "expected an obstacle inside the walls (|x| <= " + formatDouble(0.5 * arena.width_m) +
               ", |y| <= " + formatDouble(0.5 * arena.height_m) + ")",
           "one reaching " + formatPoint(worst), line);
    }
  }

  const Eigen::Vector2d start = arena.start.position();
  if (!arena.containsWithMargin(start, robot_radius_m)) {
    fail(source, "start",
         "expected a position at least the robot radius " + formatDouble(robot_radius_m) +
             " m inside the walls",
         formatPoint(start), start_line);
  }
  for (std::size_t i = 0; i < arena.obstacles.size(); ++i) {
    if (arena.obstacles[i].overlapsDisc(start, robot_radius_m)) {
      fail(source, "start",
           "expected a position whose robot disc (radius " + formatDouble(robot_radius_m) +
               " m) is free of obstacles",
           formatPoint(start) + " overlapping obstacles[" + std::to_string(i) + "]", start_line);
    }
  }
}

// ------------------------------------------------------------------------------------------------
// YAML reading with one-line errors "SOURCE: KEY: expected WHAT, got VALUE (line N)".

// Type tests that are false (instead of throwing) for a missing key.
bool isScalar(const YAML::Node& n) { return n.IsDefined() && n.IsScalar(); }
bool isMap(const YAML::Node& n) { return n.IsDefined() && n.IsMap(); }
bool isSequence(const YAML::Node& n) { return n.IsDefined() && n.IsSequence(); }

class YamlReader {
 public:
  explicit YamlReader(std::string source) : source_(std::move(source)) {}

  static int lineOf(const YAML::Node& node) {
    if (!node.IsDefined()) return -1;
    const YAML::Mark mark = node.Mark();
    return mark.is_null() ? -1 : mark.line;
  }

  // What a node is, for "got ...": scalar text, "a list of N items", "a map", "nothing".
  static std::string describe(const YAML::Node& node) {
    if (!node.IsDefined()) return "nothing (missing key)";
    switch (node.Type()) {
      case YAML::NodeType::Null:
        return "nothing (null)";
      case YAML::NodeType::Sequence:
        if (node.size() == 0) return "an empty list";
        return "a list of " + std::to_string(node.size()) + (node.size() == 1 ? " item" : " items");
      case YAML::NodeType::Map:
        return "a map";
      case YAML::NodeType::Scalar: {
        std::string text;
        for (char c : node.Scalar()) text += (static_cast<unsigned char>(c) < 0x20) ? ' ' : c;
        if (text.size() > 40) text = text.substr(0, 37) + "...";
        return node.Tag() == "!" ? "the string \"" + text + "\"" : "'" + text + "'";
      }
      default:
        return "an undefined node";
    }
  }

  [[noreturn]] void fail(const std::string& key, const std::string& expected, const YAML::Node& got,
                         const YAML::Node& where) const {
    vgn::fail(source_, key, expected, describe(got), lineOf(got) >= 0 ? lineOf(got) : lineOf(where));
  }
  [[noreturn]] void failText(const std::string& key, const std::string& expected, const std::string& got,
                             int line) const {
    vgn::fail(source_, key, expected, got, line);
  }

  // Refuses keys outside `allowed` and duplicate keys; `node` must be a map.
  void requireMap(const YAML::Node& node, const std::string& key, const YAML::Node& parent,
                  const std::vector<std::string>& allowed, const std::string& what) const {
    if (!isMap(node)) fail(key, "expected " + what, node, parent);
    std::vector<std::string> seen;
    for (const auto& kv : node) {
      const std::string prefix = key.empty() ? "" : key + ".";
      if (!kv.first.IsScalar()) fail(key, "expected string keys", kv.first, node);
      const std::string name = kv.first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : "|") + a;
        failText(prefix + name, "expected a known key (" + list + ")", "an unknown key", lineOf(kv.first));
      }
      if (std::find(seen.begin(), seen.end(), name) != seen.end()) {
        failText(prefix + name, "expected each key once", "a duplicate key", lineOf(kv.first));
      }
      seen.push_back(name);
    }
  }

  enum class Range { kFinite, kPositive, kNonNegative, kUnit };

  double number(const YAML::Node& node, const std::string& key, Range range, const YAML::Node& parent) const {
    const char* what = range == Range::kFinite        ? "expected a finite number"
                       : range == Range::kPositive    ? "expected a positive number"
                       : range == Range::kNonNegative ? "expected a non-negative number"
                                                      : "expected a reflectance in [0, 1]";
    double value = 0.0;
    if (!isScalar(node) || node.Tag() == "!" || !YAML::convert<double>::decode(node, value)) {
      fail(key, what, node, parent);
    }
    bool ok = std::isfinite(value);
    if (range == Range::kPositive) ok = ok && value > 0.0;
    if (range == Range::kNonNegative) ok = ok && value >= 0.0;
    if (range == Range::kUnit) ok = ok && value >= 0.0 && value <= 1.0;
    if (!ok) fail(key, what, node, parent);
    return value;
  }

  Eigen::Vector2d vec2(const YAML::Node& node, const std::string& key, Range range, const std::string& what,
                       const YAML::Node& parent) const {
    if (!isSequence(node) || node.size() != 2) {
      fail(key, "expected a list of 2 numbers " + what, node, parent);
    }
    return {number(node[0], key + "[0]", range, node), number(node[1], key + "[1]", range, node)};
  }

  // A surface: exactly one of `reflectance` or `pattern` in `node` (a map).
  Surface surface(const YAML::Node& node, const std::string& key) const {
    const YAML::Node r = node["reflectance"];
    const YAML::Node p = node["pattern"];
    const std::string prefix = key.empty() ? "" : key + ".";
    if (r.IsDefined() && p.IsDefined()) {
      failText(key, "expected exactly one of reflectance or pattern", "both", lineOf(node));
    }
    if (!r.IsDefined() && !p.IsDefined()) {
      failText(key, "expected exactly one of reflectance or pattern", "neither", lineOf(node));
    }
    Surface s;
    if (r.IsDefined()) {
      s.reflectance = number(r, prefix + "reflectance", Range::kUnit, node);
      return s;
    }
    requireMap(p, prefix + "pattern", node, {"stripe_width_m", "reflectances"},
               "a map {stripe_width_m, reflectances}");
    s.stripe_width_m = number(p["stripe_width_m"], prefix + "pattern.stripe_width_m", Range::kPositive, p);
    const YAML::Node list = p["reflectances"];
    if (!isSequence(list) || list.size() == 0) {
      fail(prefix + "pattern.reflectances", "expected a non-empty list of reflectances in [0, 1]", list, p);
    }
    for (std::size_t k = 0; k < list.size(); ++k) {
      s.stripes.push_back(
          number(list[k], prefix + "pattern.reflectances[" + std::to_string(k) + "]", Range::kUnit, list));
    }
    return s;
  }

  std::string scalarText(const YAML::Node& node, const std::string& key, const std::string& what,
                         const YAML::Node& parent) const {
    if (!isScalar(node)) fail(key, "expected " + what, node, parent);
    return node.Scalar();
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

Obstacle parseObstacle(const YamlReader& in, const YAML::Node& node, const std::string& key,
                       const YAML::Node& list) {
  using Range = YamlReader::Range;
  if (!isMap(node)) in.fail(key, "expected an obstacle map with a type", node, list);
  const std::string type = in.scalarText(node["type"], key + ".type", "circle, box or polygon", node);
  const int line = YamlReader::lineOf(node);
  Obstacle o;
  if (type == "circle") {
    in.requireMap(node, key, list, {"type", "center_m", "radius_m", "height_m", "reflectance", "pattern"},
                  "");
    const Eigen::Vector2d c = in.vec2(node["center_m"], key + ".center_m", Range::kFinite, "[x, y]", node);
    const double r = in.number(node["radius_m"], key + ".radius_m", Range::kPositive, node);
    const double h = in.number(node["height_m"], key + ".height_m", Range::kPositive, node);
    o = makeCircleObstacle(c, r, h, in.surface(node, key));
  } else if (type == "box") {
    in.requireMap(node, key, list,
                  {"type", "center_m", "size_m", "yaw_rad", "height_m", "reflectance", "pattern"}, "");
    const Eigen::Vector2d c = in.vec2(node["center_m"], key + ".center_m", Range::kFinite, "[x, y]", node);
    const Eigen::Vector2d s =
        in.vec2(node["size_m"], key + ".size_m", Range::kPositive, "[size_x, size_y]", node);
    const YAML::Node yaw_node = node["yaw_rad"];
    const double yaw =
        yaw_node.IsDefined() ? in.number(yaw_node, key + ".yaw_rad", Range::kFinite, node) : 0.0;
    const double h = in.number(node["height_m"], key + ".height_m", Range::kPositive, node);
    o = makeBoxObstacle(c, s, yaw, h, in.surface(node, key));
  } else if (type == "polygon") {
    in.requireMap(node, key, list, {"type", "vertices_m", "height_m", "reflectance", "pattern"}, "");
    const YAML::Node vs = node["vertices_m"];
    if (!isSequence(vs)) in.fail(key + ".vertices_m", "expected a list of 3 to 8 points [x, y]", vs, node);
    if (vs.size() < kMinPolygonVertices || vs.size() > kMaxPolygonVertices) {
      in.failText(key + ".vertices_m", "expected 3 to 8 vertices", std::to_string(vs.size()),
                  YamlReader::lineOf(vs));
    }
    std::vector<Eigen::Vector2d> vertices;
    for (std::size_t k = 0; k < vs.size(); ++k) {
      vertices.push_back(
          in.vec2(vs[k], key + ".vertices_m[" + std::to_string(k) + "]", Range::kFinite, "[x, y]", vs));
    }
    const double h = in.number(node["height_m"], key + ".height_m", Range::kPositive, node);
    const Surface surface = in.surface(node, key);
    try {
      o = makePolygonObstacle(vertices, h, surface);
    } catch (const InvalidArgument& e) {
      // makePolygonObstacle says "makePolygonObstacle: expected ..., got ..."
      const std::string problem = std::string(e.what()).substr(std::string("makePolygonObstacle: ").size());
      const std::size_t split = problem.find(", got ");
      in.failText(key + ".vertices_m", problem.substr(0, split), problem.substr(split + 6), line);
    }
  } else {
    in.failText(key + ".type", "expected circle, box or polygon", YamlReader::describe(node["type"]),
                YamlReader::lineOf(node["type"]));
  }
  return o;
}

std::string yamlString(const std::string& s) {
  bool plain = !s.empty() && std::isalpha(static_cast<unsigned char>(s[0]));
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) plain = false;
  }
  // Plain words YAML would read as null or a boolean.
  static const char* kSpecial[] = {"null", "Null", "NULL", "true", "True", "TRUE", "false", "False", "FALSE",
                                   "yes",  "Yes",  "YES",  "no",   "No",   "NO",   "on",    "On",    "ON",
                                   "off",  "Off",  "OFF",  "y",    "Y",    "n",    "N"};
  for (const char* special : kSpecial) {
    if (s == special) plain = false;
  }
  if (plain) return s;
  std::string out = "\"";
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string surfaceYaml(const Surface& s) {
  if (!s.patterned()) return "reflectance: " + formatDouble(s.reflectance);
  std::string out = "pattern: {stripe_width_m: " + formatDouble(s.stripe_width_m) + ", reflectances: [";
  for (std::size_t k = 0; k < s.stripes.size(); ++k) out += (k ? ", " : "") + formatDouble(s.stripes[k]);
  return out + "]}";
}

std::string vecYaml(const Eigen::Vector2d& v) {
  return "[" + formatDouble(v.x()) + ", " + formatDouble(v.y()) + "]";
}

}  // namespace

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

Arena parseArena(const std::string& yaml_text, const std::string& source, double robot_radius_m) {
  using Range = YamlReader::Range;
  const YamlReader in(source);
  YAML::Node loaded;
  try {
    loaded = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    std::string where = "(document)";
    if (!e.mark.is_null()) {
      where = "line " + std::to_string(e.mark.line + 1) + ", column " + std::to_string(e.mark.column + 1);
    }
    fail(source, where, "expected valid YAML", "a syntax error: " + e.msg);
  }
  const YAML::Node& root = loaded;  // const: operator[] must not insert missing keys
  if (!isMap(root)) {
    fail(source, "(document)", std::string("expected a map with format: ") + kFormat,
         root.IsNull() ? "an empty document" : YamlReader::describe(root));
  }
  const std::string format = in.scalarText(root["format"], "format", kFormat, root);
  if (format != kFormat) in.fail("format", std::string("expected ") + kFormat, root["format"], root);
  int version = 0;
  const YAML::Node version_node = root["version"];
  if (!isScalar(version_node) || version_node.Tag() == "!" ||
      !YAML::convert<int>::decode(version_node, version) || version != kVersion) {
    in.fail("version", "expected " + std::to_string(kVersion), version_node, root);
  }
  in.requireMap(root, "", root,
                {"format", "version", "name", "size_m", "wall", "floor_reflectance", "sky_reflectance",
                 "start", "obstacles"},
                "a map");

  Arena arena;
  const YAML::Node name = root["name"];
  arena.name = name.IsDefined() ? in.scalarText(name, "name", "a string", root) : fileStem(source);
  const Eigen::Vector2d size = in.vec2(root["size_m"], "size_m", Range::kPositive, "[width, height]", root);
  arena.width_m = size.x();
  arena.height_m = size.y();

  const YAML::Node wall = root["wall"];
  in.requireMap(wall, "wall", root, {"height_m", "reflectance", "pattern"},
                "a map {height_m, reflectance or pattern}");
  arena.wall_height_m = in.number(wall["height_m"], "wall.height_m", Range::kPositive, wall);
  arena.wall = in.surface(wall, "wall");

  if (root["floor_reflectance"].IsDefined()) {
    arena.floor_reflectance = in.number(root["floor_reflectance"], "floor_reflectance", Range::kUnit, root);
  }
  if (root["sky_reflectance"].IsDefined()) {
    arena.sky_reflectance = in.number(root["sky_reflectance"], "sky_reflectance", Range::kUnit, root);
  }

  const YAML::Node start = root["start"];
  in.requireMap(start, "start", root, {"x_m", "y_m", "theta_rad"}, "a map {x_m, y_m, theta_rad}");
  arena.start.x = in.number(start["x_m"], "start.x_m", Range::kFinite, start);
  arena.start.y = in.number(start["y_m"], "start.y_m", Range::kFinite, start);
  arena.start.theta = in.number(start["theta_rad"], "start.theta_rad", Range::kFinite, start);

  std::vector<int> obstacle_lines;
  const YAML::Node obstacles = root["obstacles"];
  if (obstacles.IsDefined() && !obstacles.IsNull()) {
    if (!isSequence(obstacles)) in.fail("obstacles", "expected a list of obstacles", obstacles, root);
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      const std::string key = "obstacles[" + std::to_string(i) + "]";
      arena.obstacles.push_back(parseObstacle(in, obstacles[i], key, obstacles));
      obstacle_lines.push_back(YamlReader::lineOf(obstacles[i]));
    }
  }
  validateImpl(arena, source, robot_radius_m, obstacle_lines, YamlReader::lineOf(start));
  return arena;
}

Arena loadArena(const std::string& path, double robot_radius_m) {
  std::string text;
  try {
    text = readFile(path);
  } catch (const IoError& e) {
    fail(path, "(file)", "expected a readable arena file", e.what());
  }
  return parseArena(text, path, robot_radius_m);
}

void validateArena(const Arena& arena, const std::string& source, double robot_radius_m) {
  validateImpl(arena, source, robot_radius_m, {}, -1);
}

std::string arenaToYaml(const Arena& arena) {
  std::ostringstream out;
  out << "format: " << kFormat << "\n";
  out << "version: " << kVersion << "\n";
  out << "name: " << yamlString(arena.name) << "\n";
  out << "size_m: [" << formatDouble(arena.width_m) << ", " << formatDouble(arena.height_m) << "]\n";
  out << "wall: {height_m: " << formatDouble(arena.wall_height_m) << ", " << surfaceYaml(arena.wall) << "}\n";
  out << "floor_reflectance: " << formatDouble(arena.floor_reflectance) << "\n";
  out << "sky_reflectance: " << formatDouble(arena.sky_reflectance) << "\n";
  out << "start: {x_m: " << formatDouble(arena.start.x) << ", y_m: " << formatDouble(arena.start.y)
      << ", theta_rad: " << formatDouble(arena.start.theta) << "}\n";
  if (arena.obstacles.empty()) {
    out << "obstacles: []\n";
    return out.str();
  }
  out << "obstacles:\n";
  for (const Obstacle& o : arena.obstacles) {
    out << "  - {";
    switch (o.shape) {
      case ObstacleShape::kCircle:
        out << "type: circle, center_m: " << vecYaml(o.center_m)
            << ", radius_m: " << formatDouble(o.radius_m);
        break;
      case ObstacleShape::kBox:
        out << "type: box, center_m: " << vecYaml(o.center_m) << ", size_m: " << vecYaml(o.size_m)
            << ", yaw_rad: " << formatDouble(o.yaw_rad);
        break;
      case ObstacleShape::kPolygon:
        out << "type: polygon, vertices_m: [";
        for (std::size_t k = 0; k < o.vertices_m.size(); ++k) {
          out << (k ? ", " : "") << vecYaml(o.vertices_m[k]);
        }
        out << "]";
        break;
    }
    out << ", height_m: " << formatDouble(o.height_m) << ", " << surfaceYaml(o.surface) << "}\n";
  }
  return out.str();
}

void saveArena(const Arena& arena, const std::string& path) { writeFileAtomically(path, arenaToYaml(arena)); }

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
                "width_m, height_m: expected positive numbers, got " + formatDouble(opt.width_m) + ", " +
                    formatDouble(opt.height_m));
  requireOption(finite(opt.wall_height_m) && opt.wall_height_m > 0.0,
                "wall_height_m: expected a positive number, got " + formatDouble(opt.wall_height_m));
  requireOption(opt.wall_reflectance >= 0.0 && opt.wall_reflectance <= 1.0,
                "wall_reflectance: expected a reflectance in [0, 1], got " +
                    formatDouble(opt.wall_reflectance));
  requireOption(opt.min_obstacles >= 0 && opt.min_obstacles <= opt.max_obstacles,
                "min_obstacles, max_obstacles: expected 0 <= min <= max, got " +
                    std::to_string(opt.min_obstacles) + ", " + std::to_string(opt.max_obstacles));
  requireOption(finite(opt.min_size_m) && finite(opt.max_size_m) && opt.min_size_m > 0.0 &&
                    opt.min_size_m <= opt.max_size_m,
                "min_size_m, max_size_m: expected 0 < min <= max, got " + formatDouble(opt.min_size_m) +
                    ", " + formatDouble(opt.max_size_m));
  requireOption(finite(opt.min_height_m) && finite(opt.max_height_m) && opt.min_height_m > 0.0 &&
                    opt.min_height_m <= opt.max_height_m,
                "min_height_m, max_height_m: expected 0 < min <= max, got " + formatDouble(opt.min_height_m) +
                    ", " + formatDouble(opt.max_height_m));
  requireOption(opt.min_reflectance >= 0.0 && opt.min_reflectance <= opt.max_reflectance &&
                    opt.max_reflectance <= 1.0,
                "min_reflectance, max_reflectance: expected 0 <= min <= max <= 1, got " +
                    formatDouble(opt.min_reflectance) + ", " + formatDouble(opt.max_reflectance));
  requireOption(opt.patterned_fraction >= 0.0 && opt.patterned_fraction <= 1.0,
                "patterned_fraction: expected a number in [0, 1], got " +
                    formatDouble(opt.patterned_fraction));
  requireOption(finite(opt.min_clearance_m) && opt.min_clearance_m >= 0.0,
                "min_clearance_m: expected a non-negative number, got " + formatDouble(opt.min_clearance_m));
  requireOption(finite(opt.start_free_radius_m) && opt.start_free_radius_m >= 0.0,
                "start_free_radius_m: expected a non-negative number, got " +
                    formatDouble(opt.start_free_radius_m));
  requireOption(finite(opt.start.x) && finite(opt.start.y) && finite(opt.start.theta),
                "start: expected a finite pose");
  const double free_radius = std::max(opt.start_free_radius_m, kDefaultRobotRadius_m);
  requireOption(std::abs(opt.start.x) <= 0.5 * opt.width_m - free_radius &&
                    std::abs(opt.start.y) <= 0.5 * opt.height_m - free_radius,
                "start: expected a position at least " + formatDouble(free_radius) +
                    " m inside the walls, got " + formatPoint(opt.start.position()));
  requireOption(opt.max_size_m + 2.0 * opt.min_clearance_m < std::min(opt.width_m, opt.height_m),
                "max_size_m + 2 min_clearance_m: expected less than the arena's smaller side " +
                    formatDouble(std::min(opt.width_m, opt.height_m)) + ", got " +
                    formatDouble(opt.max_size_m + 2.0 * opt.min_clearance_m));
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
