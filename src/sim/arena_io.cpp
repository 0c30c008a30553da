// Arena file I/O: YAML parsing with one-line errors "SOURCE: KEY: expected WHAT, got VALUE (line N)",
// and serialisation that reads back to the same arena.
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

#include "arena_detail.h"

namespace vgn {

using namespace arena_detail;

namespace {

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

}  // namespace vgn
