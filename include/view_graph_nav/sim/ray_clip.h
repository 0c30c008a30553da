// Cyrus–Beck clipping of a ray against a convex counter-clockwise outline, shared by the ray caster and
// the renderer's fast path (which precomputes the edges) so that both find the same hits bit for bit.
#pragma once

#include <algorithm>
#include <limits>

#include <Eigen/Core>

namespace vgn {

// Where the ray origin + t·dir enters the convex region bounded by `edge_count` edges; `edge(k)` gives
// edge k's start point and outward (unnormalised) normal, (e.y, −e.x) for the edge vector e. Returns the
// entry distance clamped to >= 0 and sets *enter_edge, or −1 when the ray misses, enters farther than
// max_t, or starts inside (entry more than behind_tolerance behind the origin).
template <typename EdgeFn>
double clipRayConvex(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, int edge_count, EdgeFn edge,
                     double max_t, double behind_tolerance, int* enter_edge) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double t_enter = -kInf;
  double t_exit = kInf;
  *enter_edge = 0;
  for (int k = 0; k < edge_count; ++k) {
    Eigen::Vector2d start;
    Eigen::Vector2d normal;
    edge(k, &start, &normal);
    // The ray point is inside edge k's half-plane iff t·(n·d) <= n·(v_k − o).
    const double num = normal.dot(start - origin);
    const double den = normal.dot(dir);
    if (den == 0.0) {
      if (num < 0.0) return -1.0;  // parallel to the edge and outside it
      continue;
    }
    const double t = num / den;
    if (den < 0.0) {
      if (t > t_enter) {
        t_enter = t;
        *enter_edge = k;
      }
    } else if (t < t_exit) {
      t_exit = t;
    }
    if (t_enter > t_exit) return -1.0;
  }
  if (t_enter < -behind_tolerance || t_enter > max_t) return -1.0;  // inside, behind or too far
  return std::max(t_enter, 0.0);
}

}  // namespace vgn
