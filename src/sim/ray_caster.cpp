// Analytic horizontal ray casting: ray/circle by the quadratic, ray/convex polygon by Cyrus–Beck
// clipping against the outward edge normals, ray/wall by the slab method on the arena rectangle.
#include "view_graph_nav/sim/ray_caster.h"
#include "view_graph_nav/sim/ray_clip.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vgn {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Entry points up to this far behind the origin (rounding of an origin on an outline) count as 0.
constexpr double kBehindTolerance_m = 1e-12;

// Entry distance of the ray into the disc (c, r), or -1 when it does not enter it ahead of the origin.
// Uses the cancellation-free form of the smaller root.
double enterDisc(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, const Eigen::Vector2d& c,
                 double r) {
  const Eigen::Vector2d f = origin - c;
  const double b = f.dot(dir);
  const double cc = f.squaredNorm() - r * r;
  const double disc = b * b - cc;
  if (disc < 0.0) return -1.0;
  const double root = std::sqrt(disc);
  double t;
  if (b < 0.0) {
    const double q = -b + root;  // > 0, the far root
    t = cc / q;                  // the near root
  } else {
    t = -(b + root);  // <= 0: the centre is not ahead
  }
  if (t < -kBehindTolerance_m) return -1.0;  // origin inside (or disc behind): no entry ahead
  return std::max(t, 0.0);
}

}  // namespace

RayCaster::RayCaster(const Arena& arena) : arena_(arena) {
  vertex_arc_m_.resize(arena_.obstacles.size());
  bounding_radius_m_.resize(arena_.obstacles.size());
  for (std::size_t i = 0; i < arena_.obstacles.size(); ++i) {
    Obstacle& o = arena_.obstacles[i];
    if (o.shape == ObstacleShape::kBox) {
      o = makeBoxObstacle(o.center_m, o.size_m, o.yaw_rad, o.height_m, o.surface);
    }
    if (o.shape != ObstacleShape::kCircle) {
      std::vector<double>& arc = vertex_arc_m_[i];
      arc.resize(o.vertices_m.size() + 1);
      arc[0] = 0.0;
      for (std::size_t k = 0; k < o.vertices_m.size(); ++k) {
        arc[k + 1] = arc[k] + (o.vertices_m[(k + 1) % o.vertices_m.size()] - o.vertices_m[k]).norm();
      }
    }
    bounding_radius_m_[i] = o.boundingRadius();
  }
}

double RayCaster::enterObstacle(int i, const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                                double max_t, double* arc_length_m) const {
  const Obstacle& o = arena_.obstacles[static_cast<std::size_t>(i)];
  if (o.shape == ObstacleShape::kCircle) {
    const double t = enterDisc(origin, dir, o.center_m, o.radius_m);
    if (t < 0.0 || t > max_t) return -1.0;
    const Eigen::Vector2d p = origin + t * dir - o.center_m;
    double angle = std::atan2(p.y(), p.x());  // from +x, counter-clockwise
    if (angle < 0.0) angle += kTwoPi;
    *arc_length_m = o.radius_m * angle;
    return t;
  }
  // Cheap rejection by the bounding circle (slightly inflated against rounding).
  const double r_bound = bounding_radius_m_[static_cast<std::size_t>(i)] * (1.0 + 1e-9) + 1e-12;
  const Eigen::Vector2d f = origin - o.center_m;
  const double b = f.dot(dir);
  const double cc = f.squaredNorm() - r_bound * r_bound;
  if (cc > 0.0 && (b >= 0.0 || b * b < cc)) return -1.0;  // outside the bounding circle and missing it
  if (cc > 0.0 && -b - std::sqrt(b * b - cc) > max_t) return -1.0;

  // Cyrus–Beck against the counter-clockwise outline (outward normal of v_k → v_k+1 is (e.y, −e.x)).
  const std::vector<Eigen::Vector2d>& v = o.vertices_m;
  const std::size_t n = v.size();
  int enter = 0;
  const double t_enter = clipRayConvex(
      origin, dir, static_cast<int>(n),
      [&](int k, Eigen::Vector2d* start, Eigen::Vector2d* normal) {
        const std::size_t kk = static_cast<std::size_t>(k);
        const Eigen::Vector2d e = v[(kk + 1) % n] - v[kk];
        *start = v[kk];
        *normal = Eigen::Vector2d(e.y(), -e.x());
      },
      max_t, kBehindTolerance_m, &enter);
  if (t_enter < 0.0) return -1.0;
  const std::size_t enter_edge = static_cast<std::size_t>(enter);
  const std::vector<double>& arc = vertex_arc_m_[static_cast<std::size_t>(i)];
  const double along = (origin + t_enter * dir - v[enter_edge]).norm();
  *arc_length_m = std::min(arc[enter_edge] + along, arc[enter_edge + 1]);
  return t_enter;
}

double RayCaster::hitWall(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                          double* arc_length_m) const {
  const double hw = 0.5 * arena_.width_m;
  const double hh = 0.5 * arena_.height_m;
  double near_t = -kInf;
  double far_x = kInf;
  double far_y = kInf;
  if (dir.x() != 0.0) {
    const double t1 = (-hw - origin.x()) / dir.x();
    const double t2 = (hw - origin.x()) / dir.x();
    near_t = std::max(near_t, std::min(t1, t2));
    far_x = std::max(t1, t2);
  } else if (std::abs(origin.x()) > hw) {
    return -1.0;
  }
  if (dir.y() != 0.0) {
    const double t1 = (-hh - origin.y()) / dir.y();
    const double t2 = (hh - origin.y()) / dir.y();
    near_t = std::max(near_t, std::min(t1, t2));
    far_y = std::max(t1, t2);
  } else if (std::abs(origin.y()) > hh) {
    return -1.0;
  }
  const double t = std::min(far_x, far_y);
  if (t < 0.0 || near_t > t) return -1.0;
  // Arc length from the corner (−w/2, −h/2), counter-clockwise: bottom, right, top, left side.
  const double w = arena_.width_m;
  const double h = arena_.height_m;
  const Eigen::Vector2d p = origin + t * dir;
  double arc;
  if (far_x <= far_y) {  // a side wall (a corner goes here too; the arc length is continuous)
    const double y = std::clamp(p.y(), -hh, hh);
    arc = dir.x() > 0.0 ? w + (y + hh) : 2.0 * w + h + (hh - y);
  } else {
    const double x = std::clamp(p.x(), -hw, hw);
    arc = dir.y() > 0.0 ? w + h + (hw - x) : x + hw;
  }
  const double perimeter = 2.0 * (w + h);
  if (arc >= perimeter) arc -= perimeter;
  *arc_length_m = arc;
  return t;
}

bool RayCaster::castFirst(const Eigen::Vector2d& origin, double angle_rad, double max_range_m,
                          RayHit* hit) const {
  const Eigen::Vector2d dir(std::cos(angle_rad), std::sin(angle_rad));
  double best = max_range_m;
  int best_obstacle = -2;  // -2: nothing, -1: wall
  double best_arc = 0.0;
  double arc = 0.0;
  const double t_wall = hitWall(origin, dir, &arc);
  if (t_wall >= 0.0 && t_wall <= best) {
    best = t_wall;
    best_obstacle = -1;
    best_arc = arc;
  }
  const int count = static_cast<int>(arena_.obstacles.size());
  for (int i = 0; i < count; ++i) {
    const double t = enterObstacle(i, origin, dir, best, &arc);
    if (t < 0.0) continue;
    // An obstacle touching the wall at the hit point wins over the wall; among obstacles the first wins.
    if (t < best || best_obstacle == -1 || best_obstacle == -2) {
      best = t;
      best_obstacle = i;
      best_arc = arc;
    }
  }
  if (best_obstacle == -2) return false;
  if (hit != nullptr) {
    hit->distance_m = best;
    hit->obstacle = best_obstacle;
    if (best_obstacle == -1) {
      hit->reflectance = arena_.wall.reflectanceAt(best_arc);
      hit->height_m = arena_.wall_height_m;
    } else {
      const Obstacle& o = arena_.obstacles[static_cast<std::size_t>(best_obstacle)];
      hit->reflectance = o.surface.reflectanceAt(best_arc);
      hit->height_m = o.height_m;
    }
  }
  return true;
}

void RayCaster::castAll(const Eigen::Vector2d& origin, double angle_rad, std::vector<RayHit>* hits) const {
  hits->clear();
  const Eigen::Vector2d dir(std::cos(angle_rad), std::sin(angle_rad));
  double wall_arc = 0.0;
  const double t_wall = hitWall(origin, dir, &wall_arc);
  const double max_t = t_wall >= 0.0 ? t_wall : kInf;
  const int count = static_cast<int>(arena_.obstacles.size());
  for (int i = 0; i < count; ++i) {
    double arc = 0.0;
    const double t = enterObstacle(i, origin, dir, max_t, &arc);
    if (t < 0.0) continue;
    const Obstacle& o = arena_.obstacles[static_cast<std::size_t>(i)];
    RayHit h;
    h.distance_m = t;
    h.reflectance = o.surface.reflectanceAt(arc);
    h.height_m = o.height_m;
    h.obstacle = i;
    hits->push_back(h);
  }
  std::sort(hits->begin(), hits->end(), [](const RayHit& a, const RayHit& b) {
    return a.distance_m < b.distance_m || (a.distance_m == b.distance_m && a.obstacle < b.obstacle);
  });
  if (t_wall >= 0.0) {
    RayHit h;
    h.distance_m = t_wall;
    h.reflectance = arena_.wall.reflectanceAt(wall_arc);
    h.height_m = arena_.wall_height_m;
    h.obstacle = -1;
    hits->push_back(h);
  }
}

}  // namespace vgn
