// fuseHeading and the exploration planner's side of the fused recalibration
// (ExplorationPlanner::recalibrationOffset; exploration_planner.cpp is near the 600-line limit).
#include "view_graph_nav/exploration/heading_fusion.h"

#include <cmath>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/exploration/exploration_planner.h"

namespace vgn {

FusedHeading fuseHeading(double prior_rad, double prior_variance_rad2, double measured_rad,
                         double measured_variance_rad2) {
  if (!std::isfinite(prior_rad) || !std::isfinite(measured_rad)) {
    throw InvalidArgument("fuseHeading: the headings must be finite, got " + formatNumber(prior_rad) + " and " +
                          formatNumber(measured_rad));
  }
  if (!(prior_variance_rad2 >= 0.0 && std::isfinite(prior_variance_rad2)) ||
      !(measured_variance_rad2 >= 0.0 && std::isfinite(measured_variance_rad2))) {
    throw InvalidArgument("fuseHeading: the variances must be finite and >= 0, got " +
                          formatNumber(prior_variance_rad2) + " and " + formatNumber(measured_variance_rad2));
  }
  FusedHeading f;
  const double total = prior_variance_rad2 + measured_variance_rad2;
  f.gain = total > 0.0 ? prior_variance_rad2 / total : 1.0;
  f.heading_rad = wrapAngle(prior_rad + f.gain * wrapAngle(measured_rad - prior_rad));
  f.variance_rad2 = (1.0 - f.gain) * prior_variance_rad2;
  return f;
}

double ExplorationPlanner::robotHeadingVariance() const {
  return anchor_heading_variance_ + relative_.covariance()(2, 2);
}

double ExplorationPlanner::recalibrationOffset(NodeId node, double heading_offset_rad) {
  const auto known = node_heading_variance_.find(node);
  // A node the planner did not record (a loaded graph) counts as exact: the paper's reset.
  const double node_variance = known == node_heading_variance_.end() ? 0.0 : known->second;
  const double measured_variance = node_variance + options_.heading_offset_variance_rad2;
  if (options_.recalibration != "fused" || leg_start_ == node || leg_start_ < 0) {
    // Reset; also when the robot's heading came from this node (the prior's error is the node's own).
    anchor_heading_variance_ = measured_variance;
    return heading_offset_rad;
  }
  const double node_heading = mapper_->graph().node(node).pose.theta;
  const FusedHeading f = fuseHeading(mapPose().theta, robotHeadingVariance(),
                                     wrapAngle(node_heading + heading_offset_rad), measured_variance);
  anchor_heading_variance_ = f.variance_rad2;
  return wrapAngle(f.heading_rad - node_heading);
}

}  // namespace vgn
