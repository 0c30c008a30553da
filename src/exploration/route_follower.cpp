#include "view_graph_nav/exploration/route_follower.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/validation.h"
#include "planner_detail.h"

namespace vgn {

using planner_detail::nodeName;

namespace {

// The localisation region is a radius around the estimate; the covariance only keeps the Mahalanobis
// test well defined.
const Eigen::Matrix3d kLocalizeCovariance = 1e-6 * Eigen::Matrix3d::Identity();

}  // namespace

RouteFollower::RouteFollower(const RoutePlannerOptions& options, MapperClient* mapper)
    : options_(options), mapper_(mapper) {
  options_.validate();
  if (mapper_ == nullptr) throw InvalidArgument("RouteFollower: mapper must not be null");
}

void RouteFollower::start(double /*t_s*/, const NavigationGoal& goal, NodeId current_node, const Pose2& odom_pose) {
  status_ = RouteFollowerStatus();
  blocked_.clear();
  failed_localize_.clear();
  replanning_ = false;
  localize_attempts_ = 0;
  odom_pose_ = odom_pose;
  last_node_ = -1;
  phase_ = Phase::kPlan;
  const ViewGraph& g = mapper_->graph();
  const GoalResolution r = resolveGoal(g, goal, options_.max_goal_distance_m);
  if (r.node < 0) {
    finish(false, r.reason);
    return;
  }
  status_.target_node = r.node;
  if (current_node >= 0 && g.hasNode(current_node)) {
    status_.current_node = current_node;
    last_node_ = current_node;
    status_.visited.push_back(current_node);
  } else {
    phase_ = Phase::kLocalize;
  }
}

void RouteFollower::onOdometry(double /*t_s*/, const Pose2& odom_pose, const Eigen::Matrix3d& /*odom_covariance*/) {
  if (odom_pose.position().allFinite() && std::isfinite(odom_pose.theta)) odom_pose_ = odom_pose;
}

Pose2 RouteFollower::mapPose() { return compose(mapper_->mapFromOdom(), odom_pose_); }

ExplorationRequest RouteFollower::finish(bool success, const std::string& reason) {
  phase_ = Phase::kDone;
  status_.finished = true;
  status_.success = success;
  status_.end_reason = reason;
  status_.next_node = -1;
  ExplorationRequest r;
  r.type = ExplorationRequest::Type::kFinished;
  r.step = ExplorationStep::kFollow;
  r.end_reason = reason;
  r.description = "route " + std::string(success ? "arrived" : "ended") + ": " + reason;
  status_.description = r.description;
  return r;
}

ExplorationRequest RouteFollower::homeTo(NodeId node, const std::string& description) {
  ExplorationRequest r;
  r.type = ExplorationRequest::Type::kHome;
  r.node = node;
  r.metric_goal_odom = transformPoint(inverse(mapper_->mapFromOdom()), mapper_->graph().node(node).pose.position());
  r.step = phase_ == Phase::kLocalize ? ExplorationStep::kRelocalize : ExplorationStep::kFollow;
  r.description = description;
  status_.next_node = node;
  status_.description = description;
  return r;
}

ExplorationRequest RouteFollower::next(double /*t_s*/, const Snapshot& view) {
  try {
    switch (phase_) {
      case Phase::kDone: return finish(status_.success, status_.end_reason);
      case Phase::kLocalize: return localize(view);
      case Phase::kPlan: return plan();
      case Phase::kLeg: return leg();
    }
  } catch (const MapperUnavailable&) {
    ExplorationRequest r;
    r.type = ExplorationRequest::Type::kWait;
    r.description = "waiting for the mapper";
    return r;
  }
  return finish(false, "error");
}

ExplorationRequest RouteFollower::plan() {
  const NodeId from = status_.current_node;
  if (from == status_.target_node) return finish(true, "arrived");
  if (replanning_) {
    if (status_.replans >= options_.max_replans) {
      return finish(false, "replan_limit: " + std::to_string(status_.replans) + " replans (max_replans)");
    }
    ++status_.replans;
  }
  RoutePlannerOptions o = options_;  // after failed legs, routes keep to driven (learned) edges
  o.shortcut_cost_factor = options_.shortcut_cost_factor * std::pow(2.0, std::min(status_.failed_legs, 20));
  const RoutePlan p = planRoute(mapper_->graph(), from, status_.target_node, o, blocked_);
  if (!p.ok) return finish(false, p.reason);
  status_.route = p.nodes;
  status_.route_shortcut = p.shortcut;
  status_.route_index = 0;
  if (replanning_) {
    status_.replanned_routes.push_back(p.nodes);
  } else {
    status_.planned_route = p.nodes;
  }
  replanning_ = false;
  phase_ = Phase::kLeg;
  return leg();
}

ExplorationRequest RouteFollower::leg() {
  const std::size_t i = static_cast<std::size_t>(status_.route_index);
  if (i + 1 >= status_.route.size()) return finish(true, "arrived");
  const NodeId to = status_.route[i + 1];
  ++status_.legs;
  return homeTo(to, "leg " + std::to_string(status_.legs) + ": " + nodeName(status_.route[i]) + " -> " + nodeName(to) +
                        (status_.route_shortcut[i] ? " (shortcut)" : "") + ", target " +
                        nodeName(status_.target_node));
}

void RouteFollower::arriveAt(NodeId node, double heading_offset_rad) {
  try {
    mapper_->recalibrate(node, odom_pose_, heading_offset_rad);
  } catch (const std::exception& e) {  // the robot is there all the same; the caller logs the refusal
    ++status_.refused_calls;
    status_.last_error = e.what();
  }
  status_.current_node = node;
  last_node_ = node;
  status_.visited.push_back(node);
}

void RouteFollower::blockSector(NodeId from, NodeId to) {
  blocked_.insert(nodePair(from, to));
  const ViewGraph& g = mapper_->graph();
  const Eigen::Vector2d p = g.node(from).pose.position();
  const Eigen::Vector2d d = g.node(to).pose.position() - p;
  const double bearing = std::atan2(d.y(), d.x());
  const std::vector<NodeId> learned = g.traversableNeighbours(from);
  for (const ViewNode& n : g.nodes()) {
    const Eigen::Vector2d e = n.pose.position() - p;
    if (n.id == from || e.norm() > options_.max_shortcut_distance_m) continue;
    if (std::find(learned.begin(), learned.end(), n.id) != learned.end()) continue;  // driven before: kept
    if (std::abs(wrapAngle(std::atan2(e.y(), e.x()) - bearing)) <= options_.failed_leg_sector_rad) {
      blocked_.insert(nodePair(from, n.id));
    }
  }
}

ExplorationRequest RouteFollower::localize(const Snapshot& view) {
  if (localize_attempts_ >= options_.max_localize_attempts) {
    return finish(false, "lost: " + std::to_string(localize_attempts_) + " localisation trials failed");
  }
  const Pose2 pose = mapPose();
  const double radius = options_.localize_radius_m * std::pow(2.0, localize_attempts_);
  ++localize_attempts_;
  const std::vector<LocalizeCandidate> candidates =
      mapper_->localize(view, pose, kLocalizeCovariance, options_.localize_mahalanobis2, radius);
  double similarity = 0.0;
  const NodeId chosen = planner_detail::similarCandidate(mapper_->graph(), candidates, options_.localize_similarity,
                                                         failed_localize_, options_.localize_choice, pose.position(),
                                                         &similarity);
  if (chosen >= 0) {
    ++status_.localizations;
    return homeTo(chosen, "relocalize: home to " + nodeName(chosen) + " (d_corr " + formatNumber(similarity) + ")");
  }
  double best = 0.0;
  const NodeId nearest =
      planner_detail::nearestCandidate(mapper_->graph(), candidates, pose.position(), failed_localize_, &best);
  if (nearest < 0) return localize(view);  // nothing new in the region: the next attempt widens it
  ++status_.localizations;
  return homeTo(nearest, "relocalize: home to the nearest " + nodeName(nearest));
}

void RouteFollower::onHomeFinished(double /*t_s*/, const HomeResult& result, const Snapshot& /*view*/) {
  const NodeId to = status_.next_node;
  status_.next_node = -1;
  if (phase_ == Phase::kDone || to < 0) return;
  if (phase_ == Phase::kLeg) {
    if (result.success) {
      arriveAt(to, result.heading_offset_rad);
      ++status_.route_index;
      if (to == status_.target_node) {
        finish(true, "arrived");
        return;
      }
      if (result.avoidance_episodes > 0) {  // Fig. 11b: replan after an avoidance episode
        ++status_.avoidance_legs;
        replanning_ = true;
        phase_ = Phase::kPlan;
      }
      return;
    }
    ++status_.failed_legs;
    if (last_node_ >= 0) {
      try {
        blockSector(last_node_, to);
      } catch (const MapperUnavailable& e) {  // the failed link is blocked first; its sector needs the graph
        ++status_.refused_calls;
        status_.last_error = e.what();
      }
    }
    status_.current_node = -1;
    failed_localize_ = {to};
    localize_attempts_ = 0;
    replanning_ = true;
    phase_ = Phase::kLocalize;
    return;
  }
  // A localisation trial.
  if (result.success) {
    arriveAt(to, result.heading_offset_rad);
    localize_attempts_ = 0;
    failed_localize_.clear();
    if (to == status_.target_node) {
      finish(true, "arrived");
      return;
    }
    phase_ = Phase::kPlan;
    return;
  }
  failed_localize_.insert(to);
}

void RouteFollower::onMoveFinished(double /*t_s*/, MoveResult /*result*/, const Snapshot& /*view*/) {
  if (phase_ != Phase::kDone) finish(false, "error: a move finished that the follower did not request");
}

}  // namespace vgn
