#include "view_graph_nav/experiments/spiral.h"

#include <algorithm>
#include <cmath>

#include "view_graph_nav/core/errors.h"

namespace vgn {

SpiralPath::SpiralPath(double start_radius_m, double turn_spacing_m, double max_radius_m, double sample_step_m)
    : start_radius_m_(start_radius_m), turn_spacing_m_(turn_spacing_m) {
  if (!(start_radius_m > 0.0) || !(max_radius_m > start_radius_m) || !(turn_spacing_m > 0.0) ||
      !(sample_step_m > 0.0) || !std::isfinite(max_radius_m)) {
    throw InvalidArgument("SpiralPath: expected 0 < start_radius < max_radius and positive turn spacing and step");
  }
  const double b = turn_spacing_m / kTwoPi;
  const double phi_end = (max_radius_m - start_radius_m) / b;
  points_.push_back(pointAtAngle(0.0));
  double phi = 0.0;
  while (phi < phi_end) {
    // ds = sqrt(r² + b²) dφ: step φ so that consecutive samples are sample_step apart.
    const double r = start_radius_m + b * phi;
    phi = std::min(phi_end, phi + sample_step_m / std::sqrt(r * r + b * b));
    const Eigen::Vector2d p = pointAtAngle(phi);
    length_m_ += (p - points_.back()).norm();
    points_.push_back(p);
  }
}

Eigen::Vector2d SpiralPath::pointAtAngle(double phi_rad) const {
  const double r = start_radius_m_ + turn_spacing_m_ * phi_rad / kTwoPi;
  return {r * std::cos(phi_rad), r * std::sin(phi_rad)};
}

PurePursuit::PurePursuit(std::vector<Eigen::Vector2d> path, double lookahead_m, double speed_m_per_s,
                         double max_omega_rad_per_s)
    : path_(std::move(path)), lookahead_m_(lookahead_m), speed_m_per_s_(speed_m_per_s), max_omega_(max_omega_rad_per_s) {
  if (path_.size() < 2 || !(lookahead_m > 0.0) || !(speed_m_per_s > 0.0) || !(max_omega_rad_per_s > 0.0)) {
    throw InvalidArgument("PurePursuit: expected a path of at least 2 points and positive lookahead, speed, omega");
  }
  cumulative_m_.push_back(0.0);
  for (std::size_t i = 1; i < path_.size(); ++i) {
    cumulative_m_.push_back(cumulative_m_.back() + (path_[i] - path_[i - 1]).norm());
  }
}

double PurePursuit::progress_m() const { return cumulative_m_[closest_]; }

Twist2 PurePursuit::command(const Pose2& pose) {
  if (done_) return {};
  const Eigen::Vector2d p = pose.position();
  // Advance the closest point within a window ahead (never backwards).
  const double window_end = cumulative_m_[closest_] + 2.0 * lookahead_m_;
  std::size_t best = closest_;
  double best_d = (path_[closest_] - p).squaredNorm();
  for (std::size_t i = closest_ + 1; i < path_.size() && cumulative_m_[i] <= window_end; ++i) {
    const double d = (path_[i] - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  closest_ = best;
  if (closest_ + 1 == path_.size() && std::sqrt(best_d) < lookahead_m_) {
    done_ = true;
    return {};
  }
  std::size_t goal = closest_;
  while (goal + 1 < path_.size() && cumulative_m_[goal] - cumulative_m_[closest_] < lookahead_m_) ++goal;
  const Eigen::Vector2d local = rotation(pose.theta).transpose() * (path_[goal] - p);
  const double alpha = std::atan2(local.y(), local.x());
  const double distance = std::max(local.norm(), 1e-6);
  Twist2 cmd;
  if (std::abs(alpha) > degToRad(60.0)) {  // far off course: turn in place first
    cmd.v_m_per_s = 0.0;
    cmd.omega_rad_per_s = std::copysign(max_omega_, alpha);
    return cmd;
  }
  cmd.v_m_per_s = speed_m_per_s_;
  cmd.omega_rad_per_s = std::clamp(2.0 * speed_m_per_s_ * std::sin(alpha) / distance, -max_omega_, max_omega_);
  return cmd;
}

}  // namespace vgn
