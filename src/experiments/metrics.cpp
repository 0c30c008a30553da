#include "view_graph_nav/experiments/metrics.h"

#include <cmath>

#include "view_graph_nav/core/errors.h"

namespace vgn {

Eigen::Vector2d Alignment::apply(const Eigen::Vector2d& p) const {
  return scale * (rotation(rotation_rad) * p) + translation;
}

Alignment alignPositions(const std::vector<Eigen::Vector2d>& estimate, const std::vector<Eigen::Vector2d>& truth,
                         bool with_scale) {
  if (estimate.size() != truth.size() || estimate.size() < 2) {
    throw InvalidArgument("alignPositions: expected two lists of the same length >= 2");
  }
  const double n = static_cast<double>(estimate.size());
  Eigen::Vector2d mean_e = Eigen::Vector2d::Zero();
  Eigen::Vector2d mean_t = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    if (!estimate[i].allFinite() || !truth[i].allFinite()) throw InvalidArgument("alignPositions: non-finite position");
    mean_e += estimate[i];
    mean_t += truth[i];
  }
  mean_e /= n;
  mean_t /= n;
  // In 2-D the optimal rotation has a closed form: θ = atan2(Σ e×t, Σ e·t) over centred points.
  double dot = 0.0;
  double cross = 0.0;
  double var_e = 0.0;
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    const Eigen::Vector2d e = estimate[i] - mean_e;
    const Eigen::Vector2d t = truth[i] - mean_t;
    dot += e.dot(t);
    cross += e.x() * t.y() - e.y() * t.x();
    var_e += e.squaredNorm();
  }
  if (var_e <= 0.0) throw InvalidArgument("alignPositions: the estimated positions all coincide");
  Alignment a;
  a.rotation_rad = std::atan2(cross, dot);
  a.scale = with_scale ? std::hypot(dot, cross) / var_e : 1.0;
  a.translation = mean_t - a.scale * (rotation(a.rotation_rad) * mean_e);
  return a;
}

PoseErrors poseErrors(const std::vector<Pose2>& estimate, const std::vector<Pose2>& truth, bool with_scale) {
  std::vector<Eigen::Vector2d> e;
  std::vector<Eigen::Vector2d> t;
  for (const Pose2& p : estimate) e.push_back(p.position());
  for (const Pose2& p : truth) t.push_back(p.position());
  PoseErrors out;
  out.alignment = alignPositions(e, t, with_scale);
  double sum_p = 0.0;
  double sum_h = 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    const double d = (out.alignment.apply(e[i]) - t[i]).norm();
    sum_p += d * d;
    out.max_position_error_m = std::max(out.max_position_error_m, d);
    const double h = wrapAngle(estimate[i].theta + out.alignment.rotation_rad - truth[i].theta);
    sum_h += h * h;
    out.max_heading_error_rad = std::max(out.max_heading_error_rad, std::abs(h));
  }
  out.position_rmse_m = std::sqrt(sum_p / static_cast<double>(e.size()));
  out.heading_rmse_rad = std::sqrt(sum_h / static_cast<double>(e.size()));
  return out;
}

}  // namespace vgn
