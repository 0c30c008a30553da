// Trajectory and map error metrics: rigid (SE(2)) and similarity (Sim(2)) alignment of estimated to
// true positions in the least-squares sense (Umeyama 1991, in 2-D), position RMSE after alignment,
// and heading RMSE after removing the aligned rotation.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"

namespace vgn {

struct Alignment {
  double scale = 1.0;       // 1 for a rigid alignment
  double rotation_rad = 0.0;
  Eigen::Vector2d translation = Eigen::Vector2d::Zero();
  // Applies the alignment to an estimated position: s·R·p + t.
  Eigen::Vector2d apply(const Eigen::Vector2d& p) const;
};

// Least-squares alignment of `estimate` onto `truth` (same length ≥ 2, not all coincident). With
// `with_scale` the scale is fitted too (similarity), otherwise it is 1 (rigid). Throws InvalidArgument.
Alignment alignPositions(const std::vector<Eigen::Vector2d>& estimate, const std::vector<Eigen::Vector2d>& truth,
                         bool with_scale);

struct PoseErrors {
  double position_rmse_m = 0.0;
  double heading_rmse_rad = 0.0;
  double max_position_error_m = 0.0;
  double max_heading_error_rad = 0.0;  // |wrapped heading difference|, after the alignment's rotation
  Alignment alignment;
};

// Errors of `estimate` against `truth` after the alignment (rigid or similarity) of the positions; the
// headings are compared after rotating the estimate by the alignment's rotation.
PoseErrors poseErrors(const std::vector<Pose2>& estimate, const std::vector<Pose2>& truth, bool with_scale);

}  // namespace vgn
