// The spiral trajectory of the paper's Fig. 6 (right) and a pure-pursuit follower for it.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"

namespace vgn {

// Archimedean spiral r(φ) = start_radius + turn_spacing · φ / 2π, counter-clockwise, starting at
// (start_radius, 0) and ending where r reaches max_radius; sampled about every `sample_step_m` of arc
// length (a first-order step in φ, within 2 %).
class SpiralPath {
 public:
  // Throws InvalidArgument unless 0 < start_radius < max_radius, turn_spacing > 0, sample_step > 0.
  SpiralPath(double start_radius_m, double turn_spacing_m, double max_radius_m, double sample_step_m = 0.005);

  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  double length_m() const { return length_m_; }
  // The point at polar angle φ (radians, from 0).
  Eigen::Vector2d pointAtAngle(double phi_rad) const;

 private:
  double start_radius_m_;
  double turn_spacing_m_;
  std::vector<Eigen::Vector2d> points_;
  double length_m_ = 0.0;
};

struct Twist2 {
  double v_m_per_s = 0.0;
  double omega_rad_per_s = 0.0;
};

// Pure pursuit along a polyline: the goal point lies `lookahead_m` ahead of the closest path point;
// the closest point only moves forward, so a path that passes near itself is followed in order.
class PurePursuit {
 public:
  PurePursuit(std::vector<Eigen::Vector2d> path, double lookahead_m, double speed_m_per_s,
              double max_omega_rad_per_s = 1.5);
  // The command for the current pose; zero once done().
  Twist2 command(const Pose2& pose);
  bool done() const { return done_; }
  // Path length up to the closest point reached so far.
  double progress_m() const;

 private:
  std::vector<Eigen::Vector2d> path_;
  std::vector<double> cumulative_m_;
  double lookahead_m_;
  double speed_m_per_s_;
  double max_omega_;
  std::size_t closest_ = 0;
  bool done_ = false;
};

}  // namespace vgn
