// Helpers shared by the arena's model (arena.cpp), file I/O (arena_io.cpp) and generator
// (arena_generator.cpp). Private to the sim library: not installed, not included from outside src/sim.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/sim/arena.h"

namespace vgn {
namespace arena_detail {

constexpr const char* kFormat = "view_graph_nav/arena";
constexpr int kVersion = 1;
constexpr int kMinPolygonVertices = 3;
constexpr int kMaxPolygonVertices = 8;  // Box2D's b2_maxPolygonVertices

std::string formatPoint(const Eigen::Vector2d& p);

double signedArea(const std::vector<Eigen::Vector2d>& v);
// Area centroid of a simple polygon (non-zero area).
Eigen::Vector2d polygonCentroid(const std::vector<Eigen::Vector2d>& v);
// Why the vertices are not a valid obstacle polygon, or "" when they are.
std::string polygonProblem(const std::vector<Eigen::Vector2d>& v);
double pointPolygonDistance(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& v);
// Clearance between two obstacles (0 when they touch or overlap).
double obstacleGap(const Obstacle& a, const Obstacle& b);
// Axis-aligned bounding box (min, max) of an obstacle.
std::pair<Eigen::Vector2d, Eigen::Vector2d> obstacleExtent(const Obstacle& o);
std::string fileStem(const std::string& path);

// The validation shared by parseArena (which knows the 1-based lines of the obstacles and the start;
// -1 when unknown) and validateArena. Throws ConfigError as core/yaml_params.h's throwConfigError.
void validateImpl(const Arena& arena, const std::string& source, double robot_radius_m,
                  const std::vector<int>& obstacle_lines, int start_line);

}  // namespace arena_detail
}  // namespace vgn
