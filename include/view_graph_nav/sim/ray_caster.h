// Horizontal ray casting through an arena: walls and obstacle outlines, analytically. Used by the IR
// sensors (first hit) and the panorama renderer (all hits along a ray, since the camera can see over
// a low obstacle to a taller one behind it).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/sim/arena.h"

namespace vgn {

struct RayHit {
  double distance_m = 0.0;   // along the ray from its origin
  double reflectance = 0.0;  // of the surface at the hit point (pattern evaluated)
  double height_m = 0.0;     // height of the surface that was hit
  int obstacle = -1;         // index into Arena::obstacles, or -1 for the wall
};

// Surfaces are seen from outside only: a ray reports the point where it enters an obstacle. A ray
// whose origin lies inside an obstacle leaves it without reporting it (a camera inside a box sees
// through it); an origin exactly on an outline reports that obstacle at distance 0 when the ray
// points into it and ignores it when the ray points away. A ray grazing a circle tangentially or
// passing exactly through a polygon corner counts as a hit. The wall hit is where the ray leaves the
// arena rectangle; a ray through a corner hits it there (its arc length is the corner's). For an
// origin outside the arena the wall hit is where the ray leaves the rectangle if it crosses it, and
// is missing otherwise.
class RayCaster {
 public:
  // Copies the arena; box corners are recomputed from centre, size and yaw.
  explicit RayCaster(const Arena& arena);

  // The first surface hit by the ray from `origin` in direction `angle_rad` (world frame) within
  // `max_range_m`, walls included. Returns false when nothing is hit within range.
  bool castFirst(const Eigen::Vector2d& origin, double angle_rad, double max_range_m, RayHit* hit) const;

  // Every obstacle entry point along the ray, sorted by distance, followed by the wall hit (always
  // last, always present for an origin inside the arena). `hits` is cleared first. Only the entry
  // into each obstacle is reported (the near side is what a camera sees).
  void castAll(const Eigen::Vector2d& origin, double angle_rad, std::vector<RayHit>* hits) const;

  const Arena& arena() const { return arena_; }

 private:
  // Entry distance of the ray into obstacle i (or a negative number when it does not enter it within
  // `max_t`), and the arc length of the entry point along the obstacle's outline.
  double enterObstacle(int i, const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, double max_t,
                       double* arc_length_m) const;
  // Distance to the wall hit (negative when none) and its arc length.
  double hitWall(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, double* arc_length_m) const;

  Arena arena_;
  // Per obstacle: arc length at each vertex (polygons and boxes) and bounding radius.
  std::vector<std::vector<double>> vertex_arc_m_;
  std::vector<double> bounding_radius_m_;
};

}  // namespace vgn
