// The measurements of a leg (§3, §4): route learning's node recording, an arrival at a node by homing
// (or by odometry, back along a short blocked leg), and what both add to the mapper — the leg's pose
// relation and heading, and with the previous leg the triplet; a leg measured from or to a node reached
// by homing carries the homing's arrival error there.
// The planner's decisions are in exploration_planner.cpp and exploration_route_following.cpp.
#include <algorithm>
#include <cmath>

#include "view_graph_nav/exploration/exploration_planner.h"

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/graph/measurements.h"
#include "view_graph_nav/vision/snapshot_ops.h"
#include "planner_detail.h"

namespace vgn {

using planner_detail::kCovarianceFloor;

void ExplorationPlanner::resetLegAt(NodeId node, double heading_offset_rad, double offset_variance_rad2, bool homed) {
  relative_.reset();
  leg_start_ = node;
  leg_start_homed_ = homed;
  leg_start_offset_rad_ = heading_offset_rad;
  leg_start_offset_variance_ = offset_variance_rad2;
  leg_start_view_ = mapper_->graph().node(node).snapshot;
}

bool ExplorationPlanner::linkLeg(NodeId to, double end_offset_rad, double end_offset_variance, bool end_homed) {
  if (leg_start_ < 0 || leg_start_ == to) return false;
  const double homing_variance = options_.homing_position_stddev_m * options_.homing_position_stddev_m;
  const Pose2 rel = relative_.pose();
  const double u = leg_start_offset_rad_;
  Eigen::Matrix3d j = Eigen::Matrix3d::Identity();
  j.topLeftCorner<2, 2>() = rotation(u);
  PoseRelation relation;
  relation.from = leg_start_;
  relation.to = to;
  const Eigen::Vector2d p = rotation(u) * rel.position();
  relation.delta = Pose2{p.x(), p.y(), wrapAngle(u + rel.theta - end_offset_rad)};
  Eigen::Matrix3d c = j * relative_.covariance() * j.transpose();
  c(2, 2) += leg_start_offset_variance_ + end_offset_variance;
  c = 0.5 * (c + c.transpose()) + kCovarianceFloor * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d integrator_covariance = c;
  // The homed ends: the leg measured from / to the robot's place, within the homing's precision of the
  // node's (isotropic, so in any frame).
  c.topLeftCorner<2, 2>() += ((leg_start_homed_ ? 1.0 : 0.0) + (end_homed ? 1.0 : 0.0)) * homing_variance *
                             Eigen::Matrix2d::Identity();
  relation.covariance = c;
  try {
    mapper_->addPoseRelation(relation);
    HeadingMeasurement heading;
    heading.from = relation.from;
    heading.to = relation.to;
    heading.delta_rad = relation.delta.theta;
    heading.variance_rad2 = c(2, 2);
    mapper_->addHeading(heading);
    headings_.addMeasurement(heading.from, heading.to, heading.variance_rad2);
    if (previous_leg_ && previous_leg_->to == leg_start_) {
      OdometryLeg first, second;
      first.from = previous_leg_->from;
      first.to = previous_leg_->to;
      first.delta = previous_leg_->delta;
      first.covariance = previous_leg_->covariance;
      second.from = relation.from;
      second.to = relation.to;
      second.delta = relation.delta;
      second.covariance = integrator_covariance;
      TripletMeasurement triplet = tripletFromLegs(first, second);
      // The homed nodes of (i, j, k): i's place shifts x_j and x_k alike, j's only x_j (the second leg
      // starts where the robot stood), k's only x_k.
      const double vi = previous_leg_->from_homed ? homing_variance : 0.0;
      const double vj = previous_leg_->to_homed ? homing_variance : 0.0;
      const double vk = end_homed ? homing_variance : 0.0;
      const Eigen::Matrix2d eye = Eigen::Matrix2d::Identity();
      triplet.covariance.topLeftCorner<2, 2>() += (vi + vj) * eye;
      triplet.covariance.bottomRightCorner<2, 2>() += (vi + vk) * eye;
      triplet.covariance.topRightCorner<2, 2>() += vi * eye;
      triplet.covariance.bottomLeftCorner<2, 2>() += vi * eye;
      mapper_->addTriplet(triplet);
    }
  } catch (const InvalidArgument& e) {
    noteError(e);
  }
  previous_leg_ = Leg{relation.from, relation.to, relation.delta, integrator_covariance, leg_start_homed_, end_homed};
  return true;
}

void ExplorationPlanner::recordNode(const Snapshot& view) {
  const NodeId id = mapper_->addNode(view, last_odom_, odom_covariance_);
  node_heading_variance_[id] = anchor_heading_variance_ = robotHeadingVariance();  // the node's heading is the robot's
  headings_.addFreeNode(id);
  linkLeg(id, 0.0, 0.0, false);
  optimizeIfDue();
  resetLegAt(id, 0.0, 0.0, false);
  status_.current_node = id;
  chain_ = true;
  chain_heading_map_rad_ = leg_direction_map_rad_;
}

void ExplorationPlanner::arriveAt(NodeId node, double heading_offset_rad, bool homed) {
  const ViewEdge* before = leg_start_ >= 0 && leg_start_ != node ? mapper_->graph().findEdge(leg_start_, node) : nullptr;
  const bool new_edge = leg_start_ >= 0 && leg_start_ != node && before == nullptr;
  if ((pending_.step == ExplorationStep::kVerify || options_.retry_failed_edges) && before != nullptr &&
      before->kind == EdgeKind::kNonTraversable) {
    mapper_->markEdge(leg_start_, node, EdgeKind::kTraversable);  // the non-edge was wrong
    if (options_.retry_failed_edges) edge_failures_.erase({std::min(leg_start_, node), std::max(leg_start_, node)});
  }
  if (!new_edge && recognised_leg_ && leg_start_ >= 0 && leg_start_ != node) {
    // A watched leg that only found a node already linked to its start: the open angle would not change
    // through the graph, so the direction is closed for the planner (or the same leg repeats).
    closed_directions_[leg_start_].push_back(leg_direction_map_rad_);
  }
  linkLeg(node, heading_offset_rad, options_.heading_offset_variance_rad2, true);
  if (new_edge) ++status_.loop_closures;
  mapper_->recalibrate(node, last_odom_, recalibrationOffset(node, heading_offset_rad));
  resetLegAt(node, heading_offset_rad, options_.heading_offset_variance_rad2, homed);
  status_.current_node = node;
  localize_attempts_ = 0;
  lost_nodes_in_a_row_ = 0;
  clearance_moves_ = 0;
  refused_turn_variance_ = 0.0;  // re-anchored at a node
  avoidance_failures_in_a_row_ = 0;
  failed_targets_.clear();
  recognised_leg_ = false;
}

void ExplorationPlanner::returnedByOdometry(const Snapshot& view) {
  const NodeId node = leg_start_;
  status_.current_node = node;  // the integrator's heading stands unless υ is usable
  double upsilon = 0.0;
  try {
    upsilon = headingOffset(view, leg_start_view_);
  } catch (const InvalidArgument&) {
    return;
  }
  try {
    const double turn = wrapAngle(mapper_->graph().node(node).pose.theta + upsilon - mapPose().theta);
    if (options_.max_recalibration_turn_rad > 0.0 && std::abs(turn) > options_.max_recalibration_turn_rad) return;
    arriveAt(node, upsilon, leg_start_homed_);  // the robot stands where it stood when the leg began
  } catch (const MapperUnavailable& e) {
    noteError(e);  // not recalibrated: the integrator's leg runs on
  } catch (const InvalidArgument& e) {
    noteError(e);
  }
}

}  // namespace vgn
