#include "view_graph_nav/ros/explorer_node.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <nav_msgs/Path.h>
#include <std_msgs/ColorRGBA.h>
#include <std_msgs/String.h>
#include <visualization_msgs/Marker.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/ros/conversions.h"

namespace vgn {

namespace {

constexpr std::size_t kMaxQueuedOdometry = 100000;
constexpr double kTickWall_s = 0.005;
constexpr double kCancelWaitWall_s = 5.0;  // how long a cancelled goal may take to report its result

MapperServiceNames serviceNames(const ExplorerNodeOptions& o) {
  MapperServiceNames n;
  n.add_node = o.add_node_service;
  n.add_relation = o.add_relation_service;
  n.mark_edge = o.mark_edge_service;
  n.get_graph = o.get_graph_service;
  n.localize = o.localize_service;
  n.recalibrate = o.recalibrate_service;
  n.optimize = o.optimize_service;
  return n;
}

double now_s() { return ros::Time::now().toSec(); }

bool endedByItself(const std::string& reason) {
  return reason == "explored" || reason == "node_budget" || reason == "time_budget";
}

// Cancels a running goal of `client` and waits (wall time, bounded) until it reports that it ended.
template <typename Client>
void cancelAndWait(Client& client) {
  if (client.getState().isDone()) return;
  client.cancelGoal();
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(kCancelWaitWall_s);
  while (ros::ok() && !client.getState().isDone() && ros::WallTime::now() < deadline) {
    ros::WallDuration(kTickWall_s).sleep();
  }
}

}  // namespace

ExplorerNode::ExplorerNode(const ExplorerNodeOptions& options, ros::NodeHandle nh, ros::NodeHandle private_nh)
    : options_(options),
      nh_(nh),
      private_nh_(private_nh),
      mapper_(serviceNames(options), options.service_wait_s),
      planner_(options.planner, &mapper_, options.seed),
      move_(nh, "move", true),
      home_(nh, "home", true),
      follower_(options.routes, &mapper_) {
  planner_.setIrBearings(irBearings(options.robot_file.empty() ? IrOptions{} : loadRobotDescription(options.robot_file).ir));
  odom_sub_ = nh_.subscribe("odom", 200, &ExplorerNode::onOdometry, this);
  snapshot_sub_ = nh_.subscribe("snapshot", 5, &ExplorerNode::onSnapshot, this);
  ir_sub_ = nh_.subscribe("ir", 10, &ExplorerNode::onIr, this);
  route_pub_ = nh_.advertise<nav_msgs::Path>("route", 1, /*latch=*/true);
  state_pub_ = private_nh_.advertise<std_msgs::String>("state", 1, /*latch=*/true);
  focus_pub_ = private_nh_.advertise<visualization_msgs::Marker>("focus_region", 1, /*latch=*/true);
  node_states_pub_ = private_nh_.advertise<visualization_msgs::Marker>("node_states", 1, /*latch=*/true);
  server_ = std::make_unique<actionlib::SimpleActionServer<view_graph_nav::ExploreAction>>(
      nh_, "explore", [this](const view_graph_nav::ExploreGoalConstPtr& goal) { execute(goal); }, false);
  server_->start();
  replanned_pub_ = nh_.advertise<nav_msgs::Path>("route_replanned", 1, /*latch=*/true);
  navigate_server_ = std::make_unique<actionlib::SimpleActionServer<view_graph_nav::NavigateAction>>(
      nh_, "navigate", [this](const view_graph_nav::NavigateGoalConstPtr& goal) { executeNavigate(goal); }, false);
  navigate_server_->start();
  std_msgs::String idle;
  idle.data = "idle: waiting for an explore goal";
  state_pub_.publish(idle);
  ROS_INFO("explorer: ready (d_min %.2f m, d_max %.2f m, seed %llu)", options_.planner.min_node_distance_m,
           options_.planner.max_node_distance_m, static_cast<unsigned long long>(options_.seed));
}

ExplorerNode::~ExplorerNode() = default;

void ExplorerNode::cancelHomeIfRunning() { cancelAndWait(home_); }

void ExplorerNode::onOdometry(const nav_msgs::Odometry& msg) {
  StampedOdometry o;
  o.t_s = msg.header.stamp.toSec();
  o.covariance = fromCovariance6(msg.pose.covariance);
  if (!fromPoseMsg(msg.pose.pose, &o.pose) || !o.covariance.allFinite()) {
    ROS_WARN_THROTTLE(5.0, "explorer: ignoring an odom message with non-finite values");
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    latest_odometry_ = o;
    if (exploring_) {
      if (odometry_.size() >= kMaxQueuedOdometry) odometry_.pop_front();
      odometry_.push_back(o);
    }
  }
  changed_.notify_all();
}

void ExplorerNode::onIr(const view_graph_nav::IrReadings& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  latest_ir_ = std::vector<std::uint16_t>(msg.values.begin(), msg.values.end());
}

void ExplorerNode::onSnapshot(const view_graph_nav::Snapshot& msg) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    latest_view_ = View{msg.header.stamp.toSec(), fromSnapshotMsg(msg)};
  }
  changed_.notify_all();
}

bool ExplorerNode::tick(Outcome* why) {
  if (!ros::ok()) {
    *why = Outcome::kShutdown;
    return false;
  }
  if (server_->isPreemptRequested() || navigate_server_->isPreemptRequested()) {
    *why = Outcome::kPaused;
    return false;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait_for(lock, std::chrono::duration<double>(kTickWall_s));
  return true;
}

std::optional<ExplorerNode::StampedOdometry> ExplorerNode::drainOdometry() {
  std::deque<StampedOdometry> queued;
  std::optional<StampedOdometry> latest;
  std::optional<std::vector<std::uint16_t>> ir;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queued.swap(odometry_);
    latest = latest_odometry_;
    ir = latest_ir_;
  }
  if (ir) planner_.onProximity(*ir);
  for (const StampedOdometry& o : queued) {
    try {
      if (navigating_) {
        follower_.onOdometry(o.t_s, o.pose, o.covariance);
      } else {
        planner_.onOdometry(o.t_s, o.pose, o.covariance);
      }
    } catch (const std::exception& e) {
      ROS_WARN_THROTTLE(5.0, "explorer: odometry refused by the planner: %s", e.what());
    }
  }
  return latest;
}

std::optional<ExplorerNode::View> ExplorerNode::newView(double after_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (latest_view_ && latest_view_->t_s > after_s) return latest_view_;
  return std::nullopt;
}

ExplorerNode::Outcome ExplorerNode::settledView(View* view, bool* missing) {
  *missing = false;
  const double settled_s = now_s() + options_.settle_s;
  Outcome why = Outcome::kDone;
  while (now_s() < settled_s) {
    if (!tick(&why)) return why;
  }
  const double deadline_s = settled_s + options_.snapshot_timeout_s;
  while (true) {
    const std::optional<View> v = newView(settled_s);
    bool have_odometry = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      have_odometry = latest_odometry_.has_value();
    }
    if (v && have_odometry) {
      *view = *v;
      return Outcome::kDone;
    }
    if (now_s() > deadline_s) {
      *missing = true;
      return Outcome::kDone;
    }
    if (now_s() > settled_s + 1.0) {  // a snapshot is due every 0.1 s: this is no longer the usual wait
      ROS_WARN_THROTTLE(2.0, "explorer: waiting for a snapshot%s stamped after %.2f s", have_odometry ? "" : " and odom",
                        settled_s);
    }
    if (!tick(&why)) return why;
  }
}

ExplorerNode::Outcome ExplorerNode::waitForPeers() {
  Outcome why = Outcome::kDone;
  while (true) {
    const bool actions = move_.waitForServer(ros::Duration(0.2)) && home_.waitForServer(ros::Duration(0.2));
    if (actions && mapper_.servicesUp()) return Outcome::kDone;
    ROS_WARN_THROTTLE(5.0, "explorer: waiting for %s", actions ? "graph_mapper's services (add_node, get_graph, ...)"
                                                               : "the homing node's move and home actions");
    if (!tick(&why)) return why;
    ros::WallDuration(0.1).sleep();
  }
}

ExplorerNode::Outcome ExplorerNode::runMove(const ExplorationRequest& request, MoveResult* result) {
  view_graph_nav::MoveGoal goal;
  goal.turn_rad = request.move.turn_rad;
  goal.distance_m = request.move.distance_m;
  const double start_s = now_s();
  double last_view_s = start_s;
  move_.sendGoal(goal);
  bool stop = false;
  bool timed_out = false;
  Outcome why = Outcome::kDone;
  while (!move_.getState().isDone()) {
    if (!tick(&why)) {
      cancelAndWait(move_);
      return why;
    }
    drainOdometry();
    if (request.watch && !stop) {
      if (const std::optional<View> v = newView(last_view_s)) {
        last_view_s = v->t_s;
        if (planner_.onView(now_s(), v->snapshot)) {
          stop = true;
          cancelAndWait(move_);
        }
      }
    }
    if (!stop && !timed_out && now_s() - start_s > options_.move_timeout_s) {
      ROS_WARN("explorer: move (%.1f deg, %.3f m) timed out after %.0f s; cancelling it", radToDeg(goal.turn_rad),
               goal.distance_m, options_.move_timeout_s);
      timed_out = true;
      cancelAndWait(move_);
    }
    publishState(false);
    if (stop || timed_out) break;
  }
  drainOdometry();
  const auto r = move_.getResult();
  if (stop) {
    *result = MoveResult::kStopped;
  } else if (timed_out) {
    *result = MoveResult::kFailed;
  } else if (move_.getState() == actionlib::SimpleClientGoalState::SUCCEEDED && r && r->success) {
    *result = MoveResult::kReached;
  } else if (r && r->obstacle) {
    *result = MoveResult::kBlocked;
  } else {
    ROS_WARN_THROTTLE(5.0, "explorer: move ended %s: %s", move_.getState().toString().c_str(),
                      r ? r->message.c_str() : "no result");
    *result = MoveResult::kFailed;
  }
  return Outcome::kDone;
}

ExplorerNode::Outcome ExplorerNode::runHome(const ExplorationRequest& request, HomeResult* result) {
  view_graph_nav::HomeGoal goal;
  goal.node_id = request.node;
  goal.use_metric_target = request.metric_goal_odom.has_value();
  if (request.metric_goal_odom) {
    goal.metric_target.x = request.metric_goal_odom->x();
    goal.metric_target.y = request.metric_goal_odom->y();
  }
  const double start_s = now_s();
  home_.sendGoal(goal);
  bool timed_out = false;
  Outcome why = Outcome::kDone;
  while (!home_.getState().isDone()) {
    if (!tick(&why)) {
      cancelAndWait(home_);
      return why;
    }
    drainOdometry();
    if (now_s() - start_s > options_.home_timeout_s) {
      ROS_WARN("explorer: homing trial to node %d timed out after %.0f s; cancelling it", goal.node_id,
               options_.home_timeout_s);
      timed_out = true;
      cancelAndWait(home_);
      break;
    }
    if (navigating_) {
      publishNavigation(false);
    } else {
      publishState(false);
    }
  }
  drainOdometry();
  const auto r = home_.getResult();
  *result = HomeResult{};
  if (timed_out) {
    result->reason = "timeout";
  } else if (home_.getState() == actionlib::SimpleClientGoalState::SUCCEEDED && r && r->success) {
    result->success = true;
    result->heading_offset_rad = r->heading_offset_rad;
    result->avoidance_episodes = r->avoidance_episodes;
    result->similarity = r->similarity;
  } else {
    result->reason = r && !r->reason.empty() ? r->reason : home_.getState().toString();
    ROS_WARN_THROTTLE(5.0, "explorer: homing trial to node %d failed: %s", goal.node_id, result->reason.c_str());
  }
  return Outcome::kDone;
}

view_graph_nav::ExploreResult ExplorerNode::result(bool success, const std::string& end_reason) const {
  const ExplorationStatus& s = planner_.status();
  view_graph_nav::ExploreResult r;
  r.success = success;
  r.end_reason = end_reason;
  r.nodes = s.nodes;
  r.edges = s.edges;
  r.dead_ends = s.dead_ends;
  r.loop_closures = s.loop_closures;
  r.homing_trials = s.homing_trials;
  r.homing_successes = s.homing_successes;
  r.relocalizations = s.relocalizations;
  r.anchor_loops = s.anchor_loops;
  r.lost_nodes = s.lost_nodes;
  r.extendable_left = s.extendable_left;
  r.implausible_recalibrations = s.implausible_recalibrations;
  r.refused_calls = s.refused_calls;
  return r;
}

ExplorerNode::Outcome ExplorerNode::beginGoal(View* view, bool* missing) {
  const Outcome why = waitForPeers();
  if (why != Outcome::kDone) return why;
  mapper_.invalidate();  // the graph may have been loaded or changed while paused
  {
    std::lock_guard<std::mutex> lock(mutex_);
    odometry_.clear();
    exploring_ = true;
  }
  return settledView(view, missing);
}

view_graph_nav::ExploreResult ExplorerNode::explore(const view_graph_nav::ExploreGoal& goal) {
  if (goal.max_nodes < 0 || !std::isfinite(goal.max_time_s) || goal.max_time_s < 0.0) {
    ROS_WARN("explorer: goal refused: max_nodes (%d) and max_time_s (%g) must be >= 0", goal.max_nodes,
             goal.max_time_s);
    return result(false, "invalid_goal");
  }
  const auto stopped = [this](Outcome why) {
    return result(false, why == Outcome::kPaused ? "paused" : "shutdown");
  };
  View view;
  bool missing = false;
  Outcome why = beginGoal(&view, &missing);
  if (why != Outcome::kDone) return stopped(why);
  if (missing) {
    ROS_WARN("explorer: no snapshot within %.1f s; the goal ends", options_.snapshot_timeout_s);
    return result(false, "no_snapshot");
  }
  const std::optional<StampedOdometry> odometry = drainOdometry();
  planner_.start(now_s(), odometry->pose, odometry->covariance, goal.max_nodes, goal.max_time_s);
  ROS_INFO("explorer: exploring (max_nodes %d, max_time_s %.0f) from a graph of %d nodes", goal.max_nodes,
           goal.max_time_s, planner_.status().nodes);
  int refused = planner_.status().refused_calls;
  while (true) {
    if (!ros::ok()) return stopped(Outcome::kShutdown);
    if (server_->isPreemptRequested()) return stopped(Outcome::kPaused);
    drainOdometry();
    const ExplorationRequest request = planner_.next(now_s(), view.snapshot);
    if (planner_.status().refused_calls != refused) {
      refused = planner_.status().refused_calls;
      ROS_WARN_THROTTLE(2.0, "explorer: mapper call refused or unanswered (%d so far): %s", refused,
                        planner_.status().last_error.c_str());
    }
    publishState(true);
    if (request.type == ExplorationRequest::Type::kFinished) {
      ROS_INFO("explorer: finished (%s): %d nodes, %d edges, %d loop closures, %d nodes still extendable",
               request.end_reason.c_str(), planner_.status().nodes, planner_.status().edges,
               planner_.status().loop_closures, planner_.status().extendable_left);
      return result(endedByItself(request.end_reason), request.end_reason);
    }
    if (request.type == ExplorationRequest::Type::kWait) {  // the mapper did not answer: ask again soon
      ROS_WARN_THROTTLE(5.0, "explorer: waiting for the mapper: %s", planner_.status().last_error.c_str());
      const double until_s = now_s() + 1.0;
      while (now_s() < until_s) {
        if (!tick(&why)) return stopped(why);
      }
      continue;
    }
    ROS_DEBUG("explorer: %s", request.description.c_str());
    MoveResult move_result = MoveResult::kFailed;
    HomeResult home_result;
    why = request.type == ExplorationRequest::Type::kMove ? runMove(request, &move_result)
                                                          : runHome(request, &home_result);
    if (why != Outcome::kDone) return stopped(why);
    why = settledView(&view, &missing);
    if (why != Outcome::kDone) return stopped(why);
    if (missing) {
      ROS_WARN("explorer: no snapshot within %.1f s after the %s; the goal ends", options_.snapshot_timeout_s,
               request.type == ExplorationRequest::Type::kMove ? "move" : "homing trial");
      return result(false, "no_snapshot");
    }
    drainOdometry();
    if (request.type == ExplorationRequest::Type::kMove) {
      planner_.onMoveFinished(now_s(), move_result, view.snapshot);
    } else {
      const int refused = planner_.status().implausible_recalibrations;
      planner_.onHomeFinished(now_s(), home_result, view.snapshot);
      if (planner_.status().implausible_recalibrations != refused) {
        ROS_WARN("explorer: %s", planner_.status().last_error.c_str());
      }
    }
  }
}

void ExplorerNode::execute(const view_graph_nav::ExploreGoalConstPtr& goal) {
  view_graph_nav::ExploreResult r;
  if (busy_.exchange(true)) {
    ROS_WARN("explorer: explore goal refused: a navigate goal runs");
    server_->setAborted(result(false, "busy"), "busy");
    return;
  }
  try {
    r = explore(*goal);
  } catch (const std::exception& e) {
    ROS_ERROR("explorer: exploration stopped by an error: %s", e.what());
    cancelAndWait(move_);
    cancelAndWait(home_);
    r = result(false, std::string("error: ") + e.what());
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    exploring_ = false;
    odometry_.clear();
  }
  busy_ = false;
  publishState(false);
  std_msgs::String state;
  state.data = "idle (" + r.end_reason + "): " + std::to_string(r.nodes) + " nodes, " + std::to_string(r.edges) +
               " edges";
  state_pub_.publish(state);
  if (r.end_reason == "paused") {
    ROS_INFO("explorer: paused at %d nodes; a new goal resumes", r.nodes);
    server_->setPreempted(r, "paused");
  } else if (r.success) {
    server_->setSucceeded(r, r.end_reason);
  } else {
    server_->setAborted(r, r.end_reason);
  }
}

void ExplorerNode::publishState(bool feedback) {
  const ros::WallTime now = ros::WallTime::now();
  if (!feedback && (now - last_state_).toSec() < 1.0 / options_.state_rate_hz) return;
  last_state_ = now;
  const ExplorationStatus& s = planner_.status();
  std_msgs::String line;
  line.data = std::string(toString(s.step)) + ": " + s.description + " [nodes " + std::to_string(s.nodes) +
              ", edges " + std::to_string(s.edges) + ", at " + std::to_string(s.current_node) + ", target " +
              std::to_string(s.target_node) + "]";
  if (line.data != last_state_line_) {
    state_pub_.publish(line);
    last_state_line_ = line.data;
  }
  view_graph_nav::ExploreFeedback f;
  f.nodes = s.nodes;
  f.edges = s.edges;
  f.step = toString(s.step);
  f.description = s.description;
  f.current_node = s.current_node;
  f.target_node = s.target_node;
  try {
    // Both from the mapper's graph (a get_graph call only after a change), the focus region from map → odom.
    const ViewGraph& graph = mapper_.graph();
    std::vector<Eigen::Vector2d> positions;
    for (const ViewNode& n : graph.nodes()) positions.push_back(n.pose.position());
    f.coverage_estimate_m2 = discUnionArea_m2(positions, options_.coverage_radius_m, options_.coverage_cell_m);
    nav_msgs::Path route;
    route.header.stamp = ros::Time::now();
    route.header.frame_id = options_.map_frame;
    for (NodeId id : planner_.route()) {
      if (!graph.hasNode(id)) continue;
      geometry_msgs::PoseStamped p;
      p.header = route.header;
      p.pose = toPoseMsg(graph.node(id).pose);
      route.poses.push_back(p);
    }
    route_pub_.publish(route);

    visualization_msgs::Marker focus;
    focus.header = route.header;
    focus.ns = "focus_region";
    focus.type = visualization_msgs::Marker::CYLINDER;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(planner_.focusCovariance());
    const Eigen::Vector2d lambda = eig.eigenvalues().cwiseMax(0.0);
    const Eigen::Vector2d major = eig.eigenvectors().col(1);
    const Eigen::Vector2d centre = planner_.focusCentre();
    const double angle = std::atan2(major.y(), major.x());
    focus.pose = toPoseMsg({centre.x(), centre.y(), angle});
    focus.pose.position.z = 0.001;
    const auto diameter = [&](double l) {
      return 2.0 * (std::sqrt(options_.planner.focus_mahalanobis2 * l) + options_.planner.focus_base_radius_m);
    };
    focus.scale.x = diameter(lambda(1));
    focus.scale.y = diameter(lambda(0));
    focus.scale.z = 0.002;
    focus.color.r = 0.2f;
    focus.color.g = 0.6f;
    focus.color.b = 1.0f;
    focus.color.a = 0.25f;
    focus.action = positions.empty() ? visualization_msgs::Marker::DELETE : visualization_msgs::Marker::ADD;
    focus_pub_.publish(focus);
    publishNodeStates(graph, route.header);
  } catch (const std::exception& e) {
    ROS_WARN_THROTTLE(5.0, "explorer: no graph for the feedback: %s", e.what());
  }
  if (feedback || server_->isActive()) server_->publishFeedback(f);
}

void ExplorerNode::publishNodeStates(const ViewGraph& graph, const std_msgs::Header& header) {
  // One sphere per node, larger than the mapper's node markers and under them: green = extendable,
  // red = dead end (not extendable, a dead-end edge recorded), grey = closed.
  visualization_msgs::Marker m;
  m.header = header;
  m.ns = "node_states";
  m.type = visualization_msgs::Marker::SPHERE_LIST;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 0.05;
  const std::vector<ExplorationPlanner::NodeState> states = planner_.nodeStates();
  for (std::size_t i = 0; i < states.size() && i < graph.nodes().size(); ++i) {
    geometry_msgs::Point p;
    p.x = graph.nodes()[i].pose.x;
    p.y = graph.nodes()[i].pose.y;
    p.z = -0.01;
    std_msgs::ColorRGBA c;
    c.a = 0.8f;
    switch (states[i]) {
      case ExplorationPlanner::NodeState::kExtendable: c.r = 0.1f, c.g = 0.8f, c.b = 0.2f; break;
      case ExplorationPlanner::NodeState::kDeadEnd: c.r = 0.9f, c.g = 0.2f, c.b = 0.1f; break;
      case ExplorationPlanner::NodeState::kClosed: c.r = c.g = c.b = 0.55f; break;
    }
    m.points.push_back(p);
    m.colors.push_back(c);
  }
  m.action = m.points.empty() ? visualization_msgs::Marker::DELETE : visualization_msgs::Marker::ADD;
  node_states_pub_.publish(m);
}

}  // namespace vgn
