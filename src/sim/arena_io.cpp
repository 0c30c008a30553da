// Arena file I/O: parsing through the core YamlReader (one-line errors "SOURCE: KEY: expected WHAT,
// got VALUE (line N)"), and serialisation that reads back to the same arena.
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
#include "view_graph_nav/core/number_format.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/core/yaml_params.h"

#include "arena_detail.h"

namespace vgn {

using namespace arena_detail;

namespace {

// A surface: exactly one of `reflectance` or `pattern` in the map `in`.
Surface parseSurface(const YamlReader& in) {
  const bool reflectance = in.has("reflectance");
  const bool pattern = in.has("pattern");
  if (reflectance == pattern) {
    in.fail("", "exactly one of reflectance or pattern", reflectance ? "both" : "neither");
  }
  Surface s;
  if (reflectance) {
    s.reflectance = in.number("reflectance", YamlRange::kUnit);
    return s;
  }
  const YamlReader p = in.child("pattern", "a map {stripe_width_m, reflectances}");
  s.stripe_width_m = p.number("stripe_width_m", YamlRange::kPositive);
  s.stripes = p.list("reflectances", "a non-empty list of numbers in [0, 1]", 1).numbers(YamlRange::kUnit);
  return s;
}

// A point [x, y] (`list` has 2 elements).
Eigen::Vector2d vec2(const YamlList& list, YamlRange range = YamlRange::kFinite) {
  return {list.number(0, range), list.number(1, range)};
}

Obstacle parseObstacle(const YamlReader& in) {
  const YAML::Node type_node = in.get("type");
  const std::string type = type_node.IsDefined() && type_node.IsScalar() ? type_node.Scalar() : "";
  if (type != "circle" && type != "box" && type != "polygon") {
    in.fail("type", "circle, box or polygon", describeYaml(type_node));
  }
  const double h = in.number("height_m", YamlRange::kPositive);
  Obstacle o;
  if (type == "circle") {
    const Eigen::Vector2d c = vec2(in.list("center_m", "a list of 2 numbers [x, y]", 2, 2));
    const double r = in.number("radius_m", YamlRange::kPositive);
    o = makeCircleObstacle(c, r, h, parseSurface(in));
  } else if (type == "box") {
    const Eigen::Vector2d c = vec2(in.list("center_m", "a list of 2 numbers [x, y]", 2, 2));
    const Eigen::Vector2d s =
        vec2(in.list("size_m", "a list of 2 numbers [size_x, size_y]", 2, 2), YamlRange::kPositive);
    const double yaw = in.optionalDouble("yaw_rad", 0.0);
    o = makeBoxObstacle(c, s, yaw, h, parseSurface(in));
  } else {
    const YamlList vs = in.list("vertices_m", "a list of 3 to 8 points [x, y]");
    if (vs.size() < kMinPolygonVertices || vs.size() > kMaxPolygonVertices) {
      vs.fail("3 to 8 vertices", std::to_string(vs.size()));
    }
    std::vector<Eigen::Vector2d> vertices;
    for (std::size_t k = 0; k < vs.size(); ++k) {
      vertices.push_back(vec2(vs.list(k, "a list of 2 numbers [x, y]", 2, 2)));
    }
    const Surface surface = parseSurface(in);
    try {
      o = makePolygonObstacle(vertices, h, surface);
    } catch (const InvalidArgument& e) {
      // makePolygonObstacle says "makePolygonObstacle: expected ..., got ..."
      const std::string problem = std::string(e.what()).substr(std::string("makePolygonObstacle: expected ").size());
      const std::size_t split = problem.find(", got ");
      in.fail("vertices_m", problem.substr(0, split), problem.substr(split + 6));
    }
  }
  in.finish();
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
  if (!s.patterned()) return "reflectance: " + formatDoubleExact(s.reflectance);
  std::string out = "pattern: {stripe_width_m: " + formatDoubleExact(s.stripe_width_m) + ", reflectances: [";
  for (std::size_t k = 0; k < s.stripes.size(); ++k) out += (k ? ", " : "") + formatDoubleExact(s.stripes[k]);
  return out + "]}";
}

std::string vecYaml(const Eigen::Vector2d& v) {
  return "[" + formatDoubleExact(v.x()) + ", " + formatDoubleExact(v.y()) + "]";
}

}  // namespace

Arena parseArena(const std::string& yaml_text, const std::string& source, double robot_radius_m) {
  const YAML::Node root = parseYaml(yaml_text, source);
  if (!root.IsMap()) {
    throwConfigError(source, "(document)", std::string("a map with format: ") + kFormat,
                     root.IsNull() ? "an empty document" : describeYaml(root), yamlLine(root));
  }
  const YamlReader in(root, source);
  // The format and version first, with their expected values in the message, so a foreign file is
  // refused as such.
  const YAML::Node format = in.get("format");
  if (!format.IsDefined() || !format.IsScalar() || format.Scalar() != kFormat) {
    in.fail("format", kFormat, describeYaml(format));
  }
  const YAML::Node version = in.get("version");
  if (!version.IsDefined() || !version.IsScalar() || version.Tag() == "!" ||
      version.Scalar() != std::to_string(kVersion)) {
    in.fail("version", std::to_string(kVersion), describeYaml(version));
  }

  Arena arena;
  arena.name = in.optionalString("name", fileStem(source));
  const Eigen::Vector2d size =
      vec2(in.list("size_m", "a list of 2 numbers [width, height]", 2, 2), YamlRange::kPositive);
  arena.width_m = size.x();
  arena.height_m = size.y();

  const YamlReader wall = in.child("wall", "a map {height_m, reflectance or pattern}");
  arena.wall_height_m = wall.number("height_m", YamlRange::kPositive);
  arena.wall = parseSurface(wall);
  wall.finish();
  arena.floor_reflectance = in.unitDouble("floor_reflectance", arena.floor_reflectance);
  arena.sky_reflectance = in.unitDouble("sky_reflectance", arena.sky_reflectance);

  const YamlReader start = in.child("start", "a map {x_m, y_m, theta_rad}");
  arena.start.x = start.number("x_m", YamlRange::kFinite);
  arena.start.y = start.number("y_m", YamlRange::kFinite);
  arena.start.theta = start.number("theta_rad", YamlRange::kFinite);
  start.finish();

  std::vector<int> obstacle_lines;
  if (in.has("obstacles")) {
    const YamlList obstacles = in.list("obstacles", "a list of obstacles");
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      const YamlReader obstacle = obstacles.map(i, "an obstacle map with a type");
      arena.obstacles.push_back(parseObstacle(obstacle));
      obstacle_lines.push_back(obstacle.line());
    }
  }
  in.finish();
  validateImpl(arena, source, robot_radius_m, obstacle_lines, start.line());
  return arena;
}

Arena loadArena(const std::string& path, double robot_radius_m) {
  return parseArena(readYamlText(path), path, robot_radius_m);
}

std::string arenaToYaml(const Arena& arena) {
  std::ostringstream out;
  out << "format: " << kFormat << "\n";
  out << "version: " << kVersion << "\n";
  out << "name: " << yamlString(arena.name) << "\n";
  out << "size_m: [" << formatDoubleExact(arena.width_m) << ", " << formatDoubleExact(arena.height_m) << "]\n";
  out << "wall: {height_m: " << formatDoubleExact(arena.wall_height_m) << ", " << surfaceYaml(arena.wall) << "}\n";
  out << "floor_reflectance: " << formatDoubleExact(arena.floor_reflectance) << "\n";
  out << "sky_reflectance: " << formatDoubleExact(arena.sky_reflectance) << "\n";
  out << "start: {x_m: " << formatDoubleExact(arena.start.x) << ", y_m: " << formatDoubleExact(arena.start.y)
      << ", theta_rad: " << formatDoubleExact(arena.start.theta) << "}\n";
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
            << ", radius_m: " << formatDoubleExact(o.radius_m);
        break;
      case ObstacleShape::kBox:
        out << "type: box, center_m: " << vecYaml(o.center_m) << ", size_m: " << vecYaml(o.size_m)
            << ", yaw_rad: " << formatDoubleExact(o.yaw_rad);
        break;
      case ObstacleShape::kPolygon:
        out << "type: polygon, vertices_m: [";
        for (std::size_t k = 0; k < o.vertices_m.size(); ++k) {
          out << (k ? ", " : "") << vecYaml(o.vertices_m[k]);
        }
        out << "]";
        break;
    }
    out << ", height_m: " << formatDoubleExact(o.height_m) << ", " << surfaceYaml(o.surface) << "}\n";
  }
  return out.str();
}

void saveArena(const Arena& arena, const std::string& path) { writeFileAtomically(path, arenaToYaml(arena)); }

}  // namespace vgn
