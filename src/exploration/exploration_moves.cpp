// The requests the planner hands to the runner (§4): a leg out of a node (extend, and the straight-on leg
// after a blocked β turn), the bypass of a blocked leg, a homing trial to a node, the escape after a
// failed trial; and the dead end a blocked leg leaves at its node.
// The planner's decisions are in exploration_planner.cpp and exploration_route_following.cpp.
#include <algorithm>
#include <cmath>

#include "view_graph_nav/exploration/exploration_planner.h"

#include "view_graph_nav/core/number_format.h"
#include "planner_detail.h"

namespace vgn {

namespace {

constexpr double kDuplicateDeadEndRad = degToRad(10.0);

}  // namespace

using planner_detail::angularDistance;
using planner_detail::nodeName;

ExplorationRequest ExplorationPlanner::legMove(double direction_map_rad, ExplorationStep step) {
  ExplorationRequest r;
  r.type = ExplorationRequest::Type::kMove;
  r.move.turn_rad = wrapAngle(direction_map_rad - mapPose().theta);
  r.move.distance_m = options_.max_node_distance_m;
  r.watch = true;  // route learning and integration
  r.step = step;
  return r;
}

ExplorationRequest ExplorationPlanner::extendFrom(NodeId node, double direction_map_rad, ExplorationStep step) {
  ++extensions_[node];
  leg_direction_map_rad_ = wrapAngle(direction_map_rad);
  beta_leg_ = false;
  bypass_steps_ = 0;
  bypass_lateral_ = false;
  ExplorationRequest r = legMove(direction_map_rad, step);
  r.description = std::string(toString(step)) + " from " + nodeName(node) + " towards " +
                  formatNumber(std::round(radToDeg(leg_direction_map_rad_))) + " deg";
  return issue(r);
}

ExplorationRequest ExplorationPlanner::straightOnMove(NodeId node) {
  ++extensions_[node];
  leg_direction_map_rad_ = chain_heading_map_rad_;  // the direction of the leg that recorded `node`
  // The same leg from `node`: its integrator runs on.
  ExplorationRequest r = legMove(leg_direction_map_rad_, ExplorationStep::kExtend);
  r.description = "extend from " + nodeName(node) + " straight on towards " +
                  formatNumber(std::round(radToDeg(leg_direction_map_rad_))) + " deg (the turn was blocked)";
  return r;
}

ExplorationRequest ExplorationPlanner::bypassMove(bool lateral, ExplorationStep step) {
  const double direction = wrapAngle(leg_direction_map_rad_ + (lateral ? bypass_side_ * 0.5 * kPi : 0.0));
  ExplorationRequest r = legMove(direction, step);  // route learning and integration go on
  // On along the leg: what is left of d_max from the start node, at least one step.
  r.move.distance_m = lateral ? options_.bypass_step_m
                              : std::max(options_.bypass_step_m,
                                         options_.max_node_distance_m - relative_.pose().position().norm());
  r.description = std::string(toString(step)) + " from " + nodeName(leg_start_) + ": " +
                  (lateral ? std::string("step ") + (bypass_side_ > 0 ? "left" : "right") + " of the obstacle (" +
                                 std::to_string(bypass_steps_) + " of " + std::to_string(options_.max_bypass_steps) + ")"
                           : std::string("on towards ") + formatNumber(std::round(radToDeg(leg_direction_map_rad_))) +
                                 " deg");
  return r;
}

void ExplorationPlanner::addDeadEndOnce(NodeId node, double bearing_map_rad) {
  for (double b : mapper_->graph().node(node).dead_end_bearings_rad) {
    if (angularDistance(b, bearing_map_rad) < kDuplicateDeadEndRad) return;
  }
  mapper_->addDeadEnd(node, bearing_map_rad);
}

Eigen::Vector2d ExplorationPlanner::odomGoalOf(NodeId node) {
  return transformPoint(inverse(mapper_->mapFromOdom()), mapper_->graph().node(node).pose.position());
}

ExplorationRequest ExplorationPlanner::homeTo(NodeId node, ExplorationStep step, const std::string& description) {
  ExplorationRequest r;
  r.type = ExplorationRequest::Type::kHome;
  r.node = node;
  r.metric_goal_odom = odomGoalOf(node);
  r.step = step;
  r.description = description;
  return issue(r);
}

ExplorationRequest ExplorationPlanner::escapeMove(double distance_m, double turn_rad, const std::string& label) const {
  ExplorationRequest r;
  r.type = ExplorationRequest::Type::kMove;
  r.move.turn_rad = turn_rad;
  r.move.distance_m = distance_m;
  r.watch = false;
  r.step = ExplorationStep::kRelocalize;
  r.description = label + ": turn " + formatNumber(std::round(radToDeg(turn_rad))) + " deg, drive " +
                  formatNumber(std::round(100 * distance_m)) + " cm";
  return r;
}

}  // namespace vgn
