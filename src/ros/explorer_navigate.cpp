// The explorer node's `navigate` action: the RouteFollower driven through the homing node's `home` action
// and graph_mapper's services, as experiments/route_run drives it in process.
#include <cmath>

#include <nav_msgs/Path.h>
#include <std_msgs/String.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/ros/conversions.h"
#include "view_graph_nav/ros/explorer_node.h"

namespace vgn {

namespace {

double now_s() { return ros::Time::now().toSec(); }

nav_msgs::Path pathOf(const ViewGraph& graph, const std::vector<NodeId>& nodes, const std::string& frame) {
  nav_msgs::Path path;
  path.header.stamp = ros::Time::now();
  path.header.frame_id = frame;
  for (NodeId id : nodes) {
    if (!graph.hasNode(id)) continue;
    geometry_msgs::PoseStamped p;
    p.header = path.header;
    p.pose = toPoseMsg(graph.node(id).pose);
    path.poses.push_back(p);
  }
  return path;
}

}  // namespace

view_graph_nav::NavigateResult ExplorerNode::navigateResult(const std::string& reason) const {
  const RouteFollowerStatus& s = follower_.status();
  view_graph_nav::NavigateResult r;
  r.success = reason == "arrived";
  r.reason = reason;
  r.target_node = s.target_node;
  r.legs = s.legs;
  r.replans = s.replans;
  r.failed_legs = s.failed_legs;
  r.visited.assign(s.visited.begin(), s.visited.end());
  return r;
}

void ExplorerNode::publishNavigation(bool feedback) {
  const ros::WallTime now = ros::WallTime::now();
  if (!feedback && (now - last_state_).toSec() < 1.0 / options_.state_rate_hz) return;
  last_state_ = now;
  const RouteFollowerStatus& s = follower_.status();
  std_msgs::String line;
  line.data = "navigate: " + s.description + " [target " + std::to_string(s.target_node) + ", at " +
              std::to_string(s.current_node) + ", replans " + std::to_string(s.replans) + "]";
  if (line.data != last_state_line_) {
    state_pub_.publish(line);
    last_state_line_ = line.data;
  }
  try {
    const ViewGraph& graph = mapper_.graph();
    route_pub_.publish(pathOf(graph, s.planned_route, options_.map_frame));
    replanned_pub_.publish(pathOf(graph, s.replans > 0 ? s.route : std::vector<NodeId>{}, options_.map_frame));
  } catch (const std::exception& e) {
    ROS_WARN_THROTTLE(5.0, "explorer: no graph for the route: %s", e.what());
  }
  view_graph_nav::NavigateFeedback f;
  f.route.assign(s.route.begin(), s.route.end());
  f.current_leg = s.legs;
  f.current_node = s.current_node;
  f.next_node = s.next_node;
  f.replans = s.replans;
  f.replanned = s.replans > 0;
  f.description = s.description;
  if (navigate_server_->isActive()) navigate_server_->publishFeedback(f);
}

view_graph_nav::NavigateResult ExplorerNode::navigate(const view_graph_nav::NavigateGoal& goal) {
  const auto stopped = [this](Outcome why) { return navigateResult(why == Outcome::kPaused ? "cancelled" : "shutdown"); };
  NavigationGoal target;
  target.node = goal.node_id;
  if (goal.node_id < 0) {
    const std::string& frame = goal.target_pose.header.frame_id;
    if (!frame.empty() && frame != options_.map_frame) {
      return navigateResult("invalid_goal: target_pose must be in frame " + options_.map_frame + ", not " + frame);
    }
    target.position_map = Eigen::Vector2d(goal.target_pose.pose.position.x, goal.target_pose.pose.position.y);
  }
  View view;
  bool missing = false;
  Outcome why = beginGoal(&view, &missing);
  if (why != Outcome::kDone) return stopped(why);
  if (missing) return navigateResult("no_snapshot");
  const std::optional<StampedOdometry> odometry = drainOdometry();
  NodeId start = goal.start_node >= 0          ? goal.start_node
                 : navigate_last_node_ >= 0 ? navigate_last_node_
                                            : planner_.status().current_node;
  if (!mapper_.graph().hasNode(start)) start = -1;
  if (goal.start_node >= 0 && start >= 0) mapper_.recalibrate(start, odometry->pose, 0.0);
  follower_.start(now_s(), target, start, odometry->pose);
  follower_.onOdometry(now_s(), odometry->pose, odometry->covariance);
  const double started_s = now_s();
  ROS_INFO("explorer: navigating from node %d to node %d", start, follower_.status().target_node);
  while (true) {
    if (!ros::ok()) return stopped(Outcome::kShutdown);
    if (navigate_server_->isPreemptRequested()) return stopped(Outcome::kPaused);
    if (now_s() - started_s > options_.navigate_timeout_s) return navigateResult("time_limit");
    drainOdometry();
    const ExplorationRequest request = follower_.next(now_s(), view.snapshot);
    publishNavigation(true);
    if (request.type == ExplorationRequest::Type::kFinished) {
      ROS_INFO("explorer: navigation ended (%s) after %d legs, %d replans", request.end_reason.c_str(),
               follower_.status().legs, follower_.status().replans);
      return navigateResult(request.end_reason);
    }
    if (request.type != ExplorationRequest::Type::kHome) {  // kWait: the mapper did not answer
      ROS_WARN_THROTTLE(5.0, "explorer: waiting for the mapper");
      const double until_s = now_s() + 1.0;
      while (now_s() < until_s) {
        if (!tick(&why)) return stopped(why);
      }
      continue;
    }
    HomeResult home_result;
    why = runHome(request, &home_result);
    if (why != Outcome::kDone) return stopped(why);
    why = settledView(&view, &missing);
    if (why != Outcome::kDone) return stopped(why);
    if (missing) return navigateResult("no_snapshot");
    drainOdometry();
    follower_.onHomeFinished(now_s(), home_result, view.snapshot);
    if (follower_.status().refused_calls > 0) {
      ROS_WARN_THROTTLE(5.0, "explorer: mapper call refused: %s", follower_.status().last_error.c_str());
    }
  }
}

void ExplorerNode::executeNavigate(const view_graph_nav::NavigateGoalConstPtr& goal) {
  if (busy_.exchange(true)) {
    ROS_WARN("explorer: navigate goal refused: an explore goal runs");
    navigate_server_->setAborted(navigateResult("busy"), "busy");
    return;
  }
  navigating_ = true;
  view_graph_nav::NavigateResult r;
  try {
    r = navigate(*goal);
  } catch (const std::exception& e) {
    ROS_ERROR("explorer: navigation stopped by an error: %s", e.what());
    r = navigateResult(std::string("error: ") + e.what());
  }
  cancelHomeIfRunning();
  if (follower_.status().current_node >= 0) navigate_last_node_ = follower_.status().current_node;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    exploring_ = false;
    odometry_.clear();
  }
  publishNavigation(true);
  navigating_ = false;
  busy_ = false;
  std_msgs::String state;
  state.data = "idle (navigate: " + r.reason + ")";
  state_pub_.publish(state);
  if (r.reason == "cancelled") {
    navigate_server_->setPreempted(r, r.reason);
  } else if (r.success) {
    navigate_server_->setSucceeded(r, r.reason);
  } else {
    ROS_WARN("explorer: navigate goal failed: %s", r.reason.c_str());
    navigate_server_->setAborted(r, r.reason);
  }
}

}  // namespace vgn
