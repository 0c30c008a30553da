// Arena: shipped files load, every kind of invalid file is refused with a one-line message naming the
// key, the YAML round trip is exact, stripe patterns (generation: test_arena_generator.cpp).
#include "view_graph_nav/sim/arena.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"

#ifndef VGN_SOURCE_DIR
#error "VGN_SOURCE_DIR must name the repository root"
#endif

namespace vgn {
namespace {

// A small valid arena; cases below replace one line of it.
const char* kValid =
    "format: view_graph_nav/arena\n"                                               // line 1
    "version: 1\n"                                                                 // line 2
    "name: small\n"                                                                // line 3
    "size_m: [3.0, 2.0]\n"                                                         // line 4
    "wall: {height_m: 0.3, reflectance: 0.9}\n"                                    // line 5
    "start: {x_m: 0.0, y_m: 0.0, theta_rad: 0.0}\n"                                // line 6
    "obstacles:\n"                                                                 // line 7
    "  - {type: circle, center_m: [0.5, 0.2], radius_m: 0.05, height_m: 0.1, reflectance: 0.2}\n"  // line 8
    "  - {type: box, center_m: [-0.4, 0.3], size_m: [0.1, 0.2], yaw_rad: 0.3, height_m: 0.2,\n"     // line 9
    "     pattern: {stripe_width_m: 0.02, reflectances: [0.2, 0.8]}}\n"
    "  - {type: polygon, vertices_m: [[0, -0.5], [0.1, -0.5], [0.05, -0.4]], height_m: 0.05,\n"  // line 11
    "     reflectance: 0.5}\n";

// Replaces the first occurrence of `from` in the valid text by `to`.
std::string variant(const std::string& from, const std::string& to) {
  std::string text = kValid;
  const std::size_t at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "variant: '" << from << "' is not in the valid text";
  } else {
    text.replace(at, from.size(), to);
  }
  return text;
}

// The message of the ConfigError parsing `text` throws; "" (and a test failure) if it parses.
std::string errorOf(const std::string& text, double robot_radius = kDefaultRobotRadius_m) {
  try {
    parseArena(text, "test.yaml", robot_radius);
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
    EXPECT_EQ(message.rfind("test.yaml: ", 0), 0u) << message;
    return message;
  }
  ADD_FAILURE() << "parsed without error:\n" << text;
  return "";
}

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "message: " << (haystack)

TEST(ArenaParse, ValidTextGivesTheDescribedArena) {
  const Arena a = parseArena(kValid, "dir/test.yaml");
  EXPECT_EQ(a.name, "small");
  EXPECT_DOUBLE_EQ(a.width_m, 3.0);
  EXPECT_DOUBLE_EQ(a.height_m, 2.0);
  EXPECT_DOUBLE_EQ(a.wall_height_m, 0.3);
  EXPECT_FALSE(a.wall.patterned());
  EXPECT_DOUBLE_EQ(a.wall.reflectance, 0.9);
  EXPECT_DOUBLE_EQ(a.floor_reflectance, 0.35);  // defaults
  EXPECT_DOUBLE_EQ(a.sky_reflectance, 0.6);
  ASSERT_EQ(a.obstacles.size(), 3u);
  EXPECT_EQ(a.obstacles[0].shape, ObstacleShape::kCircle);
  EXPECT_DOUBLE_EQ(a.obstacles[0].radius_m, 0.05);
  const Obstacle& box = a.obstacles[1];
  EXPECT_EQ(box.shape, ObstacleShape::kBox);
  ASSERT_EQ(box.vertices_m.size(), 4u);
  // First corner is the box frame's (−w/2, −h/2) rotated by the yaw.
  const Eigen::Vector2d first = Eigen::Vector2d(-0.4, 0.3) + rotation(0.3) * Eigen::Vector2d(-0.05, -0.1);
  EXPECT_NEAR((box.vertices_m[0] - first).norm(), 0.0, 1e-15);
  EXPECT_TRUE(box.surface.patterned());
  EXPECT_EQ(box.surface.stripes, (std::vector<double>{0.2, 0.8}));
  const Obstacle& tri = a.obstacles[2];
  EXPECT_EQ(tri.shape, ObstacleShape::kPolygon);
  EXPECT_NEAR((tri.center_m - Eigen::Vector2d(0.05, -0.5 + 0.1 / 3)).norm(), 0.0, 1e-12);  // centroid

  // Without a name the file stem is used.
  EXPECT_EQ(parseArena(variant("name: small\n", ""), "some/dir/my_arena.yaml").name, "my_arena");
}

TEST(ArenaParse, RefusesTextThatIsNotAnArenaDocument) {
  std::string m = errorOf("{ [ unbalanced");
  EXPECT_CONTAINS(m, "expected valid YAML");
  EXPECT_CONTAINS(m, "line 1");
  m = errorOf(variant("size_m: [3.0, 2.0]", "size_m: [3.0, 2.0"));  // error found on the next line
  EXPECT_CONTAINS(m, "expected valid YAML");
  EXPECT_CONTAINS(m, "line 5");
  m = errorOf("just a sentence");
  EXPECT_CONTAINS(m, "(document): expected a map");
  m = errorOf("");
  EXPECT_CONTAINS(m, "empty document");
  m = errorOf("- 1\n- 2\n");
  EXPECT_CONTAINS(m, "got a list of 2 items");
}

TEST(ArenaParse, RefusesWrongOrMissingFormatAndVersion) {
  EXPECT_CONTAINS(errorOf(variant("format: view_graph_nav/arena\n", "")),
                  "format: expected view_graph_nav/arena");
  EXPECT_CONTAINS(errorOf(variant("format: view_graph_nav/arena\n", "")), "missing key");
  EXPECT_CONTAINS(errorOf(variant("view_graph_nav/arena", "view_graph_nav/graph")),
                  "format: expected view_graph_nav/arena, got 'view_graph_nav/graph' (line 1)");
  EXPECT_CONTAINS(errorOf(variant("version: 1", "version: 2")), "version: expected 1, got '2'");
  EXPECT_CONTAINS(errorOf(variant("version: 1", "version: 1.5")), "version: expected 1, got '1.5'");
  EXPECT_CONTAINS(errorOf(variant("version: 1\n", "")), "version: expected 1, got nothing (missing key)");
}

TEST(ArenaParse, RefusesMissingRequiredKeys) {
  EXPECT_CONTAINS(errorOf(variant("size_m: [3.0, 2.0]\n", "")), "size_m: expected a list of 2 numbers");
  EXPECT_CONTAINS(errorOf(variant("wall: {height_m: 0.3, reflectance: 0.9}\n", "")), "wall: expected a map");
  EXPECT_CONTAINS(errorOf(variant("height_m: 0.3, ", "")),
                  "wall.height_m: expected a positive number, got nothing");
  EXPECT_CONTAINS(errorOf(variant("start: {x_m: 0.0, y_m: 0.0, theta_rad: 0.0}\n", "")),
                  "start: expected a map");
  EXPECT_CONTAINS(errorOf(variant(", theta_rad: 0.0", "")),
                  "start.theta_rad: expected a finite number, got nothing");
  EXPECT_CONTAINS(errorOf(variant("radius_m: 0.05, ", "")),
                  "obstacles[0].radius_m: expected a positive number");
  EXPECT_CONTAINS(errorOf(variant("{type: circle, ", "{")),
                  "obstacles[0].type: expected circle, box or polygon");
  EXPECT_CONTAINS(errorOf(variant("height_m: 0.2,", "")),
                  "obstacles[1].height_m: expected a positive number");
  // The obstacle list itself is optional.
  const std::string text = kValid;
  EXPECT_TRUE(parseArena(text.substr(0, text.find("obstacles:")), "test.yaml").obstacles.empty());
}

TEST(ArenaParse, RefusesWrongTypes) {
  EXPECT_CONTAINS(errorOf(variant("[3.0, 2.0]", "three")),
                  "size_m: expected a list of 2 numbers [width, height], got 'three'");
  EXPECT_CONTAINS(errorOf(variant("[3.0, 2.0]", "3.0")), "size_m: expected a list of 2 numbers");
  EXPECT_CONTAINS(errorOf(variant("[3.0, 2.0]", "[3.0, 2.0, 1.0]")), "got a list of 3 items");
  EXPECT_CONTAINS(errorOf(variant("[3.0, 2.0]", "[3.0, wide]")),
                  "size_m[1]: expected a positive number, got 'wide'");
  EXPECT_CONTAINS(errorOf(variant("[3.0, 2.0]", "[3.0, '2.0']")),
                  "size_m[1]: expected a positive number, got the string \"2.0\"");
  EXPECT_CONTAINS(errorOf(variant("[3.0, 2.0]", "[3.0, [2.0]]")),
                  "size_m[1]: expected a positive number, got a list of 1 item");
  EXPECT_CONTAINS(errorOf(variant("center_m: [0.5, 0.2]", "center_m: [0.5]")),
                  "obstacles[0].center_m: expected a list of 2 numbers");
  EXPECT_CONTAINS(errorOf(variant("center_m: [0.5, 0.2]", "center_m: {x: 0.5}")),
                  "obstacles[0].center_m: expected a list of 2 numbers [x, y], got a map");
  EXPECT_CONTAINS(errorOf(variant("reflectance: 0.2}", "reflectance: true}")),
                  "obstacles[0].reflectance: expected a number in [0, 1], got 'true'");
  EXPECT_CONTAINS(errorOf(variant("x_m: 0.0", "x_m: [0.0]")),
                  "start.x_m: expected a finite number, got a list of 1 item");
  EXPECT_CONTAINS(errorOf(variant("[[0, -0.5], [0.1, -0.5]", "[[0, -0.5], 0.1")),
                  "obstacles[2].vertices_m[1]: expected a list of 2 numbers");
  EXPECT_CONTAINS(errorOf(variant("vertices_m: [[0, -0.5], [0.1, -0.5], [0.05, -0.4]]", "vertices_m: 3")),
                  "obstacles[2].vertices_m: expected a list of 3 to 8 points");
  const std::string head = std::string(kValid).substr(0, std::string(kValid).find("obstacles:"));
  EXPECT_CONTAINS(errorOf(head + "obstacles: 3\n"),
                  "obstacles: expected a list of obstacles, got '3' (line 7)");
  EXPECT_CONTAINS(errorOf(head + "obstacles: [3]\n"),
                  "obstacles[0]: expected an obstacle map with a type, got '3'");
  EXPECT_CONTAINS(errorOf(variant("name: small", "name: [a, b]")),
                  "name: expected a string, got a list of 2 items");
}

TEST(ArenaParse, RefusesNonFiniteAndOutOfRangeNumbers) {
  EXPECT_CONTAINS(errorOf(variant("[3.0, 2.0]", "[.nan, 2.0]")),
                  "size_m[0]: expected a positive number, got '.nan'");
  EXPECT_CONTAINS(errorOf(variant("[3.0, 2.0]", "[.inf, 2.0]")),
                  "size_m[0]: expected a positive number, got '.inf'");
  EXPECT_CONTAINS(errorOf(variant("x_m: 0.0", "x_m: -.inf")),
                  "start.x_m: expected a finite number, got '-.inf'");
  EXPECT_CONTAINS(errorOf(variant("yaw_rad: 0.3", "yaw_rad: .NaN")),
                  "obstacles[1].yaw_rad: expected a finite number");
  EXPECT_CONTAINS(errorOf(variant("[3.0, 2.0]", "[0, 2.0]")),
                  "size_m[0]: expected a positive number, got '0'");
  EXPECT_CONTAINS(errorOf(variant("[3.0, 2.0]", "[3.0, -2]")),
                  "size_m[1]: expected a positive number, got '-2'");
  EXPECT_CONTAINS(errorOf(variant("height_m: 0.3", "height_m: 0")),
                  "wall.height_m: expected a positive number, got '0'");
  EXPECT_CONTAINS(errorOf(variant("radius_m: 0.05", "radius_m: -0.1")),
                  "test.yaml: obstacles[0].radius_m: expected a positive number, got '-0.1' (line 8)");
  EXPECT_CONTAINS(errorOf(variant("size_m: [0.1, 0.2]", "size_m: [0.1, 0]")),
                  "obstacles[1].size_m[1]: expected a positive number");
  // Obstacles must be taller than 0.
  EXPECT_CONTAINS(errorOf(variant("height_m: 0.1,", "height_m: 0,")),
                  "obstacles[0].height_m: expected a positive number, got '0'");
  EXPECT_CONTAINS(errorOf(variant("height_m: 0.05,", "height_m: -0.05,")),
                  "obstacles[2].height_m: expected a positive number");
  // Reflectances in [0, 1]; the borders are allowed.
  EXPECT_CONTAINS(errorOf(variant("reflectance: 0.9", "reflectance: 1.5")),
                  "wall.reflectance: expected a number in [0, 1], got '1.5'");
  EXPECT_CONTAINS(errorOf(variant("reflectance: 0.2", "reflectance: -0.1")),
                  "obstacles[0].reflectance: expected a number in [0, 1]");
  EXPECT_CONTAINS(errorOf(variant("name: small\n", "name: small\nfloor_reflectance: 2\n")),
                  "floor_reflectance: expected a number in [0, 1], got '2' (line 4)");
  EXPECT_CONTAINS(errorOf(variant("name: small\n", "name: small\nsky_reflectance: -1\n")),
                  "sky_reflectance: expected a number in [0, 1], got '-1' (line 4)");
  EXPECT_CONTAINS(errorOf(variant("[0.2, 0.8]", "[0.2, 1.01]")),
                  "obstacles[1].pattern.reflectances[1]: expected a number in [0, 1], got '1.01'");
  EXPECT_NO_THROW(parseArena(variant("reflectance: 0.9", "reflectance: 1"), "test.yaml"));
  EXPECT_NO_THROW(parseArena(variant("reflectance: 0.2", "reflectance: 0"), "test.yaml"));
}

TEST(ArenaParse, RefusesBadSurfaces) {
  EXPECT_CONTAINS(errorOf(variant("reflectance: 0.9}",
                                  "reflectance: 0.9, pattern: {stripe_width_m: 0.1, reflectances: [0.5]}}")),
                  "wall: expected exactly one of reflectance or pattern, got both");
  EXPECT_CONTAINS(errorOf(variant(", reflectance: 0.2}", "}")),
                  "obstacles[0]: expected exactly one of reflectance or pattern, got neither");
  EXPECT_CONTAINS(errorOf(variant("reflectances: [0.2, 0.8]", "reflectances: []")),
                  "obstacles[1].pattern.reflectances: expected a non-empty list of numbers in [0, 1], "
                  "got an empty list");
  EXPECT_CONTAINS(errorOf(variant("reflectances: [0.2, 0.8]", "reflectances: 0.5")),
                  "obstacles[1].pattern.reflectances: expected a non-empty list");
  EXPECT_CONTAINS(errorOf(variant("stripe_width_m: 0.02", "stripe_width_m: 0")),
                  "obstacles[1].pattern.stripe_width_m: expected a positive number, got '0'");
  EXPECT_CONTAINS(errorOf(variant("stripe_width_m: 0.02", "stripe_width_m: -0.02")),
                  "obstacles[1].pattern.stripe_width_m");
  EXPECT_CONTAINS(errorOf(variant("stripe_width_m: 0.02, ", "")),
                  "obstacles[1].pattern.stripe_width_m: expected a positive number, got nothing");
  EXPECT_CONTAINS(errorOf(variant("pattern: {stripe_width_m: 0.02, reflectances: [0.2, 0.8]}",
                                  "pattern: 0.5")),
                  "obstacles[1].pattern: expected a map {stripe_width_m, reflectances}, got '0.5'");
}

TEST(ArenaParse, RefusesUnknownObstacleTypesAndUnknownKeys) {
  EXPECT_CONTAINS(errorOf(variant("type: circle", "type: cone")),
                  "obstacles[0].type: expected circle, box or polygon, got 'cone'");
  // A misspelt required key: the missing key's message names the unread one.
  EXPECT_CONTAINS(errorOf(variant("radius_m: 0.05", "raduis_m: 0.05")),
                  "test.yaml: obstacles[0].radius_m: expected a positive number, got nothing (missing key; "
                  "misspelt as 'raduis_m' (line 8)?) (line 8)");
  // A misspelt optional key is refused once the map is read.
  EXPECT_CONTAINS(errorOf(variant("yaw_rad: 0.3", "yaw_rda: 0.3")),
                  "test.yaml: obstacles[1].yaw_rda: expected a known key (center_m, height_m, pattern, reflectance, "
                  "size_m, type, yaw_rad), got an unknown key (line 9)");
  // A key of another shape is unknown for this one.
  EXPECT_CONTAINS(errorOf(variant("radius_m: 0.05", "radius_m: 0.05, yaw_rad: 0")),
                  "obstacles[0].yaw_rad: expected a known key");
  EXPECT_CONTAINS(errorOf(variant("obstacles:", "obstacle:")), "obstacle: expected a known key");
  EXPECT_CONTAINS(errorOf(variant("height_m: 0.3", "heigth_m: 0.3")),
                  "wall.height_m: expected a positive number, got nothing (missing key; misspelt as 'heigth_m' (line 5)?) (line 5)");
  // No hint when no unread key is close to the missing one; the unread key is refused once the rest is read.
  EXPECT_CONTAINS(errorOf(variant("theta_rad", "yaw_rad")),
                  "start.theta_rad: expected a finite number, got nothing (missing key) (line 6)");
  EXPECT_CONTAINS(errorOf(variant("x_m: 0.0, ", "x_m: 0.0, colour: 1, ")),
                  "start.colour: expected a known key (theta_rad, x_m, y_m), got an unknown key (line 6)");
  EXPECT_CONTAINS(errorOf(variant("reflectances:", "reflectance:")),
                  "obstacles[1].pattern.reflectances: expected a non-empty list of numbers in [0, 1], got nothing "
                  "(missing key; misspelt as 'reflectance' (line 10)?)");
  EXPECT_CONTAINS(errorOf(variant("name: small", "nmae: small")), "test.yaml: nmae: expected a known key (");
  EXPECT_CONTAINS(errorOf(variant("name: small\n", "name: small\nname: other\n")),
                  "name: expected each key once, got a duplicate key");
}

TEST(ArenaParse, RefusesBadPolygons) {
  const std::string tri = "vertices_m: [[0, -0.5], [0.1, -0.5], [0.05, -0.4]]";
  EXPECT_CONTAINS(errorOf(variant(tri, "vertices_m: [[0, -0.5], [0.1, -0.5]]")),
                  "obstacles[2].vertices_m: expected 3 to 8 vertices, got 2");
  EXPECT_CONTAINS(errorOf(variant(tri, "vertices_m: [[0,0], [1,0], [1.5,0.3], [1.7,0.7], [1.7,1], [1.5,1.2],"
                                       " [1,1.4], [0.5,1.3], [0,1]]")),
                  "obstacles[2].vertices_m: expected 3 to 8 vertices, got 9");
  // A dart: (0.05, −0.45) pushed inwards makes a reflex corner.
  EXPECT_CONTAINS(errorOf(variant(tri, "vertices_m: [[0, -0.5], [0.05, -0.45], [0.1, -0.5], [0.05, -0.3]]")),
                  "obstacles[2].vertices_m: expected a convex polygon");
  EXPECT_CONTAINS(errorOf(variant(tri, "vertices_m: [[0, -0.5], [0.1, -0.5], [0.2, -0.5]]")),
                  "obstacles[2].vertices_m: expected a non-degenerate polygon, got collinear vertices");
  EXPECT_CONTAINS(errorOf(variant(tri, "vertices_m: [[0, -0.5], [0.1, -0.5], [0.1, -0.5], [0.05, -0.4]]")),
                  "obstacles[2].vertices_m: expected a non-degenerate polygon, got a repeated vertex");
  // A pentagram turns left at every vertex but winds twice.
  std::string star = "vertices_m: [";
  for (int k = 0; k < 5; ++k) {
    const double a = 2.0 * kTwoPi * k / 5;
    star += (k ? ", [" : "[") + std::to_string(0.1 * std::cos(a)) + ", " +
            std::to_string(-0.5 + 0.1 * std::sin(a)) + "]";
  }
  EXPECT_CONTAINS(errorOf(variant(tri, star + "]")),
                  "obstacles[2].vertices_m: expected a convex polygon, got a self-intersecting outline");
  // Clockwise is fine and is stored counter-clockwise, keeping the first vertex.
  const Arena a = parseArena(variant(tri, "vertices_m: [[0, -0.5], [0.05, -0.4], [0.1, -0.5]]"), "test.yaml");
  const auto& v = a.obstacles[2].vertices_m;
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0], Eigen::Vector2d(0, -0.5));
  EXPECT_EQ(v[1], Eigen::Vector2d(0.1, -0.5));
  EXPECT_EQ(v[2], Eigen::Vector2d(0.05, -0.4));
}

TEST(ArenaParse, RefusesObstaclesOutsideTheWalls) {
  EXPECT_CONTAINS(errorOf(variant("center_m: [0.5, 0.2]", "center_m: [5, 0.2]")),
                  "obstacles[0]: expected an obstacle inside the walls");
  // Partly outside: the circle reaches x = 1.52 > 1.5.
  EXPECT_CONTAINS(errorOf(variant("center_m: [0.5, 0.2]", "center_m: [1.47, 0.2]")),
                  "obstacles[0]: expected an obstacle inside the walls (|x| <= 1.5, |y| <= 1), "
                  "got one reaching (1.52");
  // Touching the wall is allowed.
  EXPECT_NO_THROW(parseArena(variant("center_m: [0.5, 0.2]", "center_m: [1.45, 0.2]"), "test.yaml"));
  // A rotated box whose corner pokes through the top wall (y = 1).
  EXPECT_CONTAINS(errorOf(variant("center_m: [-0.4, 0.3]", "center_m: [-0.4, 0.9]")),
                  "obstacles[1]: expected an obstacle inside the walls");
  EXPECT_CONTAINS(errorOf(variant("[0.05, -0.4]]", "[0.05, -1.01]]")),
                  "obstacles[2]: expected an obstacle inside the walls");
}

TEST(ArenaParse, RefusesABadStartPose) {
  EXPECT_CONTAINS(errorOf(variant("x_m: 0.0", "x_m: 2.0")),
                  "start: expected a position at least the robot radius 0.0275 m inside the walls, "
                  "got (2, 0)");
  // Inside, but the robot disc reaches through the wall; fine for a point robot.
  const std::string near_wall = variant("x_m: 0.0", "x_m: 1.49");
  EXPECT_CONTAINS(errorOf(near_wall), "start: expected a position at least");
  EXPECT_NO_THROW(parseArena(near_wall, "test.yaml", 0.0));
  // The circle at (0.5, 0.2) of radius 0.05: a start 0.08 from its centre is 0.03 from its outline.
  const std::string near_circle = variant("x_m: 0.0, y_m: 0.0", "x_m: 0.58, y_m: 0.2");
  EXPECT_NO_THROW(parseArena(near_circle, "test.yaml"));  // 0.03 > 0.0275
  EXPECT_CONTAINS(errorOf(near_circle, 0.04),
                  "start: expected a position whose robot disc (radius 0.04 m) is free of obstacles, "
                  "got (0.58, 0.2) overlapping obstacles[0]");
  // On top of the box.
  EXPECT_CONTAINS(errorOf(variant("x_m: 0.0, y_m: 0.0", "x_m: -0.4, y_m: 0.3")), "overlapping obstacles[1]");
}

TEST(ArenaLoad, MissingFileNamesThePath) {
  const std::string path = "/nonexistent/dir/arena.yaml";
  try {
    loadArena(path);
    FAIL() << "loaded a missing file";
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), path);
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

TEST(ArenaLoad, ShippedClutteredArena) {
  const Arena a = loadArena(std::string(VGN_SOURCE_DIR) + "/config/arenas/cluttered_300x300.yaml");
  EXPECT_EQ(a.name, "cluttered_300x300");
  EXPECT_DOUBLE_EQ(a.width_m, 3.0);
  EXPECT_DOUBLE_EQ(a.height_m, 3.0);
  EXPECT_GE(a.wall.reflectance, 0.85);
  EXPECT_GE(a.obstacles.size(), 15u);
  EXPECT_LE(a.obstacles.size(), 25u);
  int circles = 0, boxes = 0, polygons = 0, patterned = 0;
  for (const Obstacle& o : a.obstacles) {
    circles += o.shape == ObstacleShape::kCircle;
    boxes += o.shape == ObstacleShape::kBox;
    polygons += o.shape == ObstacleShape::kPolygon;
    patterned += o.surface.patterned();
  }
  EXPECT_GT(circles, 0);
  EXPECT_GT(boxes, 0);
  EXPECT_GT(polygons, 0);
  EXPECT_GT(patterned, 0);
  EXPECT_TRUE(a.discIsFree(a.start.position(), 0.2));
  EXPECT_EQ(parseArena(arenaToYaml(a), "again"), a);
}

TEST(ArenaLoad, ShippedToyHouseArena) {
  const Arena a = loadArena(std::string(VGN_SOURCE_DIR) + "/config/arenas/toyhouses_140x120.yaml");
  EXPECT_DOUBLE_EQ(a.width_m, 1.4);
  EXPECT_DOUBLE_EQ(a.height_m, 1.2);
  EXPECT_GE(a.obstacles.size(), 8u);
  EXPECT_LE(a.obstacles.size(), 12u);
  for (const Obstacle& o : a.obstacles) {
    EXPECT_EQ(o.shape, ObstacleShape::kBox);
    EXPECT_GE(o.height_m, 0.06);
    EXPECT_LE(o.height_m, 0.15);
    EXPECT_TRUE(o.surface.patterned());
  }
  // Room for the spiral of radius ~45 cm around the centre start.
  EXPECT_DOUBLE_EQ(a.start.x, 0.0);
  EXPECT_DOUBLE_EQ(a.start.y, 0.0);
  EXPECT_TRUE(a.discIsFree({0.0, 0.0}, 0.5));
}

// ------------------------------------------------------------------------------------------------

Arena handMadeArena() {
  Arena a;
  a.name = "odd name: \"quoted\"";
  a.width_m = 2.5;
  a.height_m = 1.0 / 3.0 + 1.5;
  a.wall_height_m = 0.1 + 0.2;  // 0.30000000000000004
  a.wall.stripe_width_m = 0.07;
  a.wall.stripes = {0.9, 0.85, 1.0 / 7.0};
  a.floor_reflectance = 0.1;
  a.sky_reflectance = 1.0;
  a.start = {0.123456789012345678, -0.3, -2.5};
  Surface plain;
  plain.reflectance = 2.0 / 3.0;
  Surface striped;
  striped.stripe_width_m = 1e-3;
  striped.stripes = {0.0, 1.0};
  a.obstacles.push_back(makeCircleObstacle({0.7, 0.5}, 0.05, 0.1, plain));
  a.obstacles.push_back(makeBoxObstacle({-0.6, -0.2}, {0.1, 0.3}, 1.0 / 3.0, 0.2, striped));
  a.obstacles.push_back(
      makePolygonObstacle({{0.1, 0.4}, {0.3, 0.45}, {0.35, 0.6}, {0.2, 0.7}, {0.05, 0.55}}, 0.05, plain));
  return a;
}

TEST(ArenaYaml, RoundTripIsExact) {
  const Arena a = handMadeArena();
  validateArena(a, "hand-made");
  const std::string text = arenaToYaml(a);
  const Arena b = parseArena(text, "round-trip");
  EXPECT_EQ(a, b);
  EXPECT_EQ(arenaToYaml(b), text);
  // Equality is not vacuous.
  Arena c = b;
  c.obstacles[2].vertices_m[3].x() = std::nextafter(c.obstacles[2].vertices_m[3].x(), 1.0);
  EXPECT_NE(a, c);
  c = b;
  c.wall.stripes[2] = 0.5;
  EXPECT_NE(a, c);
}

TEST(ArenaYaml, EmptyObstacleListAndSaveLoad) {
  Arena a = handMadeArena();
  a.obstacles.clear();
  a.name = "plain_name";
  const std::string text = arenaToYaml(a);
  EXPECT_NE(text.find("obstacles: []"), std::string::npos);
  EXPECT_NE(text.find("name: plain_name\n"), std::string::npos);
  EXPECT_EQ(parseArena(text, "x"), a);
  const std::string path = ::testing::TempDir() + "vgn_test_arena_save.yaml";
  saveArena(handMadeArena(), path);
  EXPECT_EQ(loadArena(path), handMadeArena());
  std::remove(path.c_str());
}

TEST(ArenaValidate, RefusesInconsistentArenasInMemory) {
  Arena a = handMadeArena();
  std::reverse(a.obstacles[2].vertices_m.begin(), a.obstacles[2].vertices_m.end());  // now clockwise
  try {
    validateArena(a, "memory");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(),
                    "memory: obstacles[2].vertices_m: expected a convex polygon with counter-clockwise "
                    "vertices");
  }
  a = handMadeArena();
  a.obstacles[1].yaw_rad += 0.1;  // corners no longer match
  EXPECT_THROW(validateArena(a, "memory"), ConfigError);
  a = handMadeArena();
  a.obstacles[0].surface.stripes = {0.5};  // patterned without a stripe width
  try {
    validateArena(a, "memory");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(),
                    "memory: obstacles[0].pattern.stripe_width_m: expected a positive number, got 0");
  }
  a = handMadeArena();
  a.width_m = std::nan("");
  EXPECT_THROW(validateArena(a, "memory"), ConfigError);
  EXPECT_THROW(validateArena(handMadeArena(), "memory", -1.0), InvalidArgument);
}

// ------------------------------------------------------------------------------------------------

TEST(Surface, StripesAtTheirBorders) {
  Surface s;
  s.stripe_width_m = 0.25;
  s.stripes = {0.1, 0.5, 0.9};
  EXPECT_DOUBLE_EQ(s.reflectanceAt(0.0), 0.1);
  EXPECT_DOUBLE_EQ(s.reflectanceAt(0.25 - 1e-6), 0.1);
  EXPECT_DOUBLE_EQ(s.reflectanceAt(0.25 - 1e-12), 0.5);  // within 1e-9 widths of the border: the next stripe
  EXPECT_DOUBLE_EQ(s.reflectanceAt(0.24), 0.1);
  EXPECT_DOUBLE_EQ(s.reflectanceAt(0.25), 0.5);
  EXPECT_DOUBLE_EQ(s.reflectanceAt(0.5), 0.9);
  EXPECT_DOUBLE_EQ(s.reflectanceAt(0.75), 0.1);  // cycles
  EXPECT_DOUBLE_EQ(s.reflectanceAt(7.6), 0.1);   // 7.6 / 0.25 = 30.4: stripe 30, 30 mod 3 = 0
  EXPECT_DOUBLE_EQ(s.reflectanceAt(7.9), 0.5);   // stripe 31
  EXPECT_DOUBLE_EQ(s.reflectanceAt(-0.01), 0.9);  // negative arc lengths cycle backwards
  EXPECT_DOUBLE_EQ(s.reflectanceAt(-0.25), 0.9);
  EXPECT_DOUBLE_EQ(s.reflectanceAt(-0.26), 0.5);
  // Decimal borders: 0.06 with 0.02 stripes is stripe 3 although 0.06 / 0.02 rounds below 3.
  Surface d;
  d.stripe_width_m = 0.02;
  d.stripes = {0.0, 0.1, 0.2, 0.3, 0.4};
  EXPECT_DOUBLE_EQ(d.reflectanceAt(0.06), 0.3);
  EXPECT_DOUBLE_EQ(d.reflectanceAt(0.1), 0.0);  // stripe 5 → 0
  EXPECT_DOUBLE_EQ(d.reflectanceAt(0.0599), 0.2);
  // Uniform surfaces ignore the arc length.
  Surface u;
  u.reflectance = 0.42;
  EXPECT_DOUBLE_EQ(u.reflectanceAt(123.0), 0.42);
  EXPECT_FALSE(u.patterned());
}

TEST(Obstacle, OverlapsDiscAndBoundingRadius) {
  const Obstacle circle = makeCircleObstacle({1.0, 0.0}, 0.2, 0.1, Surface());
  EXPECT_TRUE(circle.overlapsDisc({1.3, 0.0}, 0.11));
  EXPECT_FALSE(circle.overlapsDisc({1.3, 0.0}, 0.09));
  EXPECT_DOUBLE_EQ(circle.boundingRadius(), 0.2);
  EXPECT_NEAR(circle.perimeter(), kTwoPi * 0.2, 1e-15);
  // Turned by 90°, the box extends ±0.2 in x and ±0.1 in y.
  const Obstacle box = makeBoxObstacle({0.0, 0.0}, {0.2, 0.4}, kPi / 2, 0.1, Surface());
  EXPECT_TRUE(box.overlapsDisc({0.25, 0.0}, 0.06));
  EXPECT_FALSE(box.overlapsDisc({0.25, 0.0}, 0.04));
  EXPECT_FALSE(box.overlapsDisc({0.0, 0.15}, 0.04));   // 0.05 from the side at y = 0.1
  EXPECT_TRUE(box.overlapsDisc({0.0, 0.0}, 0.001));    // centre inside
  EXPECT_TRUE(box.overlapsDisc({0.23, 0.13}, 0.043));  // corner (0.2, 0.1) at distance √0.0018 = 0.0424
  EXPECT_FALSE(box.overlapsDisc({0.23, 0.13}, 0.042));
  EXPECT_NEAR(box.boundingRadius(), std::hypot(0.1, 0.2), 1e-15);
  EXPECT_NEAR(box.perimeter(), 1.2, 1e-15);
}

TEST(Arena, ContainsWithMarginAndDiscIsFree) {
  const Arena a = parseArena(kValid, "test.yaml");
  EXPECT_TRUE(a.containsWithMargin({1.39, 0.89}, 0.1));
  EXPECT_FALSE(a.containsWithMargin({1.41, 0.0}, 0.1));
  EXPECT_FALSE(a.containsWithMargin({0.0, -0.91}, 0.1));
  EXPECT_TRUE(a.discIsFree({0.0, 0.0}, 0.1));
  EXPECT_FALSE(a.discIsFree({0.5, 0.2}, 0.01));  // inside the circle
  EXPECT_FALSE(a.discIsFree({1.45, 0.0}, 0.1));  // through the wall
}

}  // namespace
}  // namespace vgn
