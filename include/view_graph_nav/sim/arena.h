// Arena description: a rectangular arena centred at the world origin, surrounded by a wall, with
// obstacles (circles, boxes, convex polygons). Each surface has a reflectance in [0, 1] or a grey
// pattern of stripes along its outline, and every obstacle has a height (the camera sees over low
// obstacles). Loaded from YAML and validated; every invalid file is refused with one line naming the
// file, the key and what was expected.
//
// File format (all lengths in metres, angles in radians, REP-103):
//
//   format: view_graph_nav/arena       # required, exactly this string
//   version: 1                          # required
//   name: cluttered_300x300             # optional, defaults to the file stem
//   size_m: [3.0, 3.0]                  # width along x, height along y; the arena spans
//                                       #   x in [-w/2, w/2], y in [-h/2, h/2]
//   wall: {height_m: 0.3, reflectance: 0.9}       # or pattern: instead of reflectance
//   floor_reflectance: 0.35             # optional, default 0.35
//   sky_reflectance: 0.6                # optional, default 0.6 (what is seen above the wall)
//   start: {x_m: 0.0, y_m: 0.0, theta_rad: 0.0}   # the robot's start pose
//   obstacles:                          # optional list
//     - {type: circle, center_m: [0.5, 0.2], radius_m: 0.05, height_m: 0.1, reflectance: 0.2}
//     - {type: box, center_m: [-0.4, 0.3], size_m: [0.1, 0.2], yaw_rad: 0.3, height_m: 0.2,
//        pattern: {stripe_width_m: 0.02, reflectances: [0.2, 0.8]}}
//     - {type: polygon, vertices_m: [[0, 0], [0.1, 0], [0.05, 0.1]], height_m: 0.05, reflectance: 0.5}
//
// A surface has exactly one of `reflectance` (uniform) or `pattern` (stripes of `stripe_width_m`
// cycling through `reflectances`, measured by arc length along the outline: for a circle from the
// +x direction counter-clockwise, for a polygon from its first vertex along its counter-clockwise
// outline, for the wall from the corner (-w/2, -h/2) counter-clockwise). Polygons are convex with 3
// to 8 vertices (Box2D's limit), in either winding; they are stored counter-clockwise.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"

namespace vgn {

// Reflectance of a surface as a function of arc length along its outline.
struct Surface {
  double reflectance = 0.5;               // used when `stripes` is empty
  double stripe_width_m = 0.0;            // > 0 when `stripes` is not empty
  std::vector<double> stripes;            // reflectances of consecutive stripes, cycled

  // Stripe k covers arc lengths [k·w, (k+1)·w) (cycled through `stripes`, also for negative arc
  // lengths); a point within 1e-9 stripe widths before a border counts as the next stripe, so that
  // borders given in decimal (0.06 with w = 0.02) land where a person expects.
  double reflectanceAt(double arc_length_m) const;
  bool patterned() const { return !stripes.empty(); }
};
// Compares what is used: `reflectance` for a uniform surface, width and stripes for a patterned one.
bool operator==(const Surface& a, const Surface& b);
inline bool operator!=(const Surface& a, const Surface& b) { return !(a == b); }

enum class ObstacleShape { kCircle, kBox, kPolygon };

struct Obstacle {
  ObstacleShape shape = ObstacleShape::kCircle;
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();  // circle and box centre; polygon centroid
  double radius_m = 0.0;                               // circles only
  Eigen::Vector2d size_m = Eigen::Vector2d::Zero();    // boxes only: extent along the box's x and y
  double yaw_rad = 0.0;                                // boxes only
  // World-frame outline, counter-clockwise; filled for boxes and polygons (4 corners for a box,
  // the first corner being (-w/2, -h/2) of the box's own frame).
  std::vector<Eigen::Vector2d> vertices_m;
  double height_m = 0.1;
  Surface surface;

  // Whether a disc of `radius` at `p` overlaps the obstacle (used for validation and generation).
  bool overlapsDisc(const Eigen::Vector2d& p, double radius) const;
  // Radius of the smallest circle around center_m that contains the obstacle.
  double boundingRadius() const;
  // Length of the outline (2πr for a circle).
  double perimeter() const;
};
bool operator==(const Obstacle& a, const Obstacle& b);
inline bool operator!=(const Obstacle& a, const Obstacle& b) { return !(a == b); }

// Obstacle constructors that fill the derived fields (box corners, polygon centroid, CCW order).
Obstacle makeCircleObstacle(const Eigen::Vector2d& center_m, double radius_m, double height_m,
                            const Surface& surface);
Obstacle makeBoxObstacle(const Eigen::Vector2d& center_m, const Eigen::Vector2d& size_m, double yaw_rad,
                         double height_m, const Surface& surface);
// Vertices in either winding; a clockwise list is reversed keeping its first vertex first. Throws
// InvalidArgument unless the vertices form a convex, non-degenerate polygon with 3 to 8 vertices.
Obstacle makePolygonObstacle(const std::vector<Eigen::Vector2d>& vertices_m, double height_m,
                             const Surface& surface);

struct Arena {
  std::string name;
  double width_m = 3.0;
  double height_m = 3.0;
  double wall_height_m = 0.3;
  Surface wall;
  double floor_reflectance = 0.35;
  double sky_reflectance = 0.6;
  Pose2 start;
  std::vector<Obstacle> obstacles;

  // Whether `p` lies inside the walls with at least `margin` to spare.
  bool containsWithMargin(const Eigen::Vector2d& p, double margin) const;
  // Whether a disc of `radius` at `p` is free of obstacles and walls.
  bool discIsFree(const Eigen::Vector2d& p, double radius) const;
};
// Exact (bitwise for doubles) equality of every field, used for the YAML round trip.
bool operator==(const Arena& a, const Arena& b);
inline bool operator!=(const Arena& a, const Arena& b) { return !(a == b); }

// Robot radius used by validation for the start pose (Khepera, Ø 55 mm).
constexpr double kDefaultRobotRadius_m = 0.0275;

// Parses and validates an arena from YAML text; `source` names the file in error messages.
// Throws ConfigError with one line "SOURCE: KEY: expected WHAT[, got VALUE]".
Arena parseArena(const std::string& yaml_text, const std::string& source,
                 double robot_radius_m = kDefaultRobotRadius_m);
// Reads, parses and validates an arena file. Throws ConfigError (also for an unreadable file).
Arena loadArena(const std::string& path, double robot_radius_m = kDefaultRobotRadius_m);
// Checks an arena already in memory (sizes, reflectances, obstacles inside the walls, start pose
// free). Throws ConfigError naming `source` and the offending key.
void validateArena(const Arena& arena, const std::string& source,
                   double robot_radius_m = kDefaultRobotRadius_m);
// Serialises to the file format above; parseArena(arenaToYaml(a)) reproduces a.
std::string arenaToYaml(const Arena& arena);
// Writes atomically.
void saveArena(const Arena& arena, const std::string& path);

// Seeded random arena generation; the same options and seed give the same arena.
struct ArenaGeneratorOptions {
  std::string name = "random";
  double width_m = 3.0;
  double height_m = 3.0;
  double wall_height_m = 0.3;
  double wall_reflectance = 0.9;
  int min_obstacles = 15;
  int max_obstacles = 25;
  double min_size_m = 0.05;     // diameter / side length range
  double max_size_m = 0.30;
  double min_height_m = 0.03;
  double max_height_m = 0.30;
  double min_reflectance = 0.1;
  double max_reflectance = 0.9;
  double patterned_fraction = 0.3;  // share of obstacles with a stripe pattern
  double min_clearance_m = 0.08;    // free gap between obstacles and to the wall
  double start_free_radius_m = 0.25;  // obstacle-free disc around the start pose
  Pose2 start;
};
// Throws InvalidArgument when the options are inconsistent or the obstacles cannot be placed.
Arena generateArena(const ArenaGeneratorOptions& options, std::uint64_t seed);

}  // namespace vgn
