#include "view_graph_nav/ros/homing_node.h"

#include <algorithm>
#include <cmath>

#include <geometry_msgs/Twist.h>

#include "view_graph_nav/GetGraph.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/ros/conversions.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/vision/snapshot_ops.h"

namespace vgn {

namespace {
constexpr double kMapperWaitS = 30.0;  // wall time for a respawning graph_mapper
}  // namespace

HomingNode::HomingNode(const HomingNodeOptions& options, ros::NodeHandle nh)
    : options_(options),
      move_relative_(options.controller.homing.relative_integrator),
      nh_(nh),
      home_server_(nh, "home", false),
      move_server_(nh, "move", false) {
  const RobotDescription robot = loadRobotDescription(options_.robot_file);
  pixels_ = robot.camera.pixels;
  sensors_ = robot.ir.sensors;
  const HomingControllerOptions& controller = options_.controller;
  method_ = std::shared_ptr<const SnapshotHoming>(makeSnapshotHoming(controller.method, pixels_, controller.warping));
  homing_ = std::make_unique<CombinedHoming>(sensors_, method_, controller.homing, options_.seed);
  move_ = std::make_unique<PolarMove>(IrSectors(sensors_, controller.homing.avoidance.front_half_width_rad,
                                                controller.homing.avoidance.rear_half_width_rad),
                                      controller.homing.move);

  cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 1);
  odom_sub_ = nh_.subscribe("odom", 50, &HomingNode::onOdometry, this);
  ir_sub_ = nh_.subscribe("ir", 10, &HomingNode::onIr, this);
  snapshot_sub_ = nh_.subscribe("snapshot", 5, &HomingNode::onSnapshot, this);
  home_server_.registerGoalCallback([this] { onHomeGoal(); });
  home_server_.registerPreemptCallback([this] { onHomePreempt(); });
  move_server_.registerGoalCallback([this] { onMoveGoal(); });
  move_server_.registerPreemptCallback([this] { onMovePreempt(); });
  home_server_.start();
  move_server_.start();
  control_timer_ =
      nh_.createTimer(ros::Duration(1.0 / options_.controller.control_rate_hz), &HomingNode::onControl, this);
  ROS_INFO("homing: %s on %d pixels, control at %.0f Hz", method_->name().c_str(), pixels_,
           options_.controller.control_rate_hz);
}

void HomingNode::onOdometry(const nav_msgs::Odometry& msg) {
  Pose2 p;
  if (!fromPoseMsg(msg.pose.pose, &p)) {
    ROS_WARN_THROTTLE(1.0, "homing: ignoring an odom message with non-finite values");
    return;
  }
  odom_pose_ = p;
  odom_stamp_s_ = msg.header.stamp.toSec();
  have_odom_ = true;
}

void HomingNode::onIr(const view_graph_nav::IrReadings& msg) {
  if (msg.values.size() != sensors_.size()) {
    ROS_WARN_THROTTLE(1.0, "homing: ignoring ir with %zu values (the robot has %zu sensors)", msg.values.size(),
                      sensors_.size());
    return;
  }
  ir_.assign(msg.values.begin(), msg.values.end());
  have_ir_ = true;
}

void HomingNode::onSnapshot(const view_graph_nav::Snapshot& msg) {
  Snapshot s = fromSnapshotMsg(msg);
  std::string why;
  if (!checkTarget(s, &why)) {
    ROS_WARN_THROTTLE(1.0, "homing: ignoring a snapshot: %s", why.c_str());
    return;
  }
  snapshot_.stamp_s = msg.header.stamp.toSec();
  snapshot_.snapshot = std::move(s);
  have_snapshot_ = true;
}

bool HomingNode::checkTarget(const Snapshot& s, std::string* why) const {
  if (s.size() != pixels_) {
    *why = "snapshot has " + std::to_string(s.size()) + " pixels, the camera has " + std::to_string(pixels_);
    return false;
  }
  try {
    requireValidSnapshot(s, "snapshot");
    normalized(s);
  } catch (const std::exception& e) {
    *why = e.what();
    return false;
  }
  return true;
}

bool HomingNode::sensorsReady(std::string* why) const {
  if (!have_odom_) *why = "no odom received yet";
  else if (!have_ir_) *why = "no ir received yet";
  else return true;
  return false;
}

void HomingNode::publish(const VelocityCommand& command) {
  geometry_msgs::Twist t;
  t.linear.x = command.v_m_per_s;
  t.angular.z = command.omega_rad_per_s;
  cmd_pub_.publish(t);
  stopped_ = command.v_m_per_s == 0.0 && command.omega_rad_per_s == 0.0;
}

void HomingNode::stopRobot() { publish(VelocityCommand{}); }

void HomingNode::onHomeGoal() {
  const auto goal = home_server_.acceptNewGoal();
  const double now = ros::Time::now().toSec();
  if (active_ == Active::kMove && move_server_.isActive()) {
    move_->cancel();
    view_graph_nav::MoveResult r;
    r.success = false;
    r.message = "preempted by a home goal";
    move_server_.setAborted(r, r.message);
  }
  view_graph_nav::HomeResult rejected;
  rejected.success = false;
  Snapshot target;
  std::string why;
  if (goal->node_id >= 0) {
    view_graph_nav::GetGraph srv;
    // A respawning graph_mapper is back within seconds with its graph (its journal): wait for it.
    bool answered = ros::service::call(options_.get_graph_service, srv);
    if (!answered) {
      ROS_WARN("homing: %s did not answer; waiting up to %.0f s for graph_mapper to come back",
               options_.get_graph_service.c_str(), kMapperWaitS);
      answered = ros::service::waitForService(options_.get_graph_service, ros::Duration(kMapperWaitS)) &&
                 ros::service::call(options_.get_graph_service, srv);
    }
    if (!answered || !srv.response.success) {
      why = "cannot get node " + std::to_string(goal->node_id) + ": service " + options_.get_graph_service +
            " did not answer";
    } else if (goal->node_id >= static_cast<int>(srv.response.graph.nodes.size())) {
      why = "unknown node id " + std::to_string(goal->node_id);
    } else {
      const auto& values = srv.response.graph.nodes[static_cast<std::size_t>(goal->node_id)].snapshot;
      target.values.assign(values.begin(), values.end());
    }
  } else {
    target = fromSnapshotMsg(goal->target);
  }
  if (why.empty()) checkTarget(target, &why);
  if (why.empty() && goal->use_metric_target &&
      (!std::isfinite(goal->metric_target.x) || !std::isfinite(goal->metric_target.y))) {
    why = "metric_target has a non-finite value";
  }
  if (why.empty()) sensorsReady(&why);
  if (!why.empty()) {
    rejected.reason = "invalid_goal";
    ROS_WARN("homing: home goal rejected: %s", why.c_str());
    home_server_.setAborted(rejected, why);
    if (active_ == Active::kHome) homing_->cancel(now);
    active_ = Active::kNone;
    stopRobot();
    return;
  }
  std::optional<Eigen::Vector2d> metric;
  if (goal->use_metric_target) metric = Eigen::Vector2d(goal->metric_target.x, goal->metric_target.y);
  homing_->start(now, odom_pose_, target, metric);
  active_ = Active::kHome;
}

void HomingNode::onHomePreempt() {
  homing_->cancel(ros::Time::now().toSec());
  view_graph_nav::HomeResult r;
  r.success = false;
  r.reason = "cancelled";
  r.iterations = homing_->status().iterations;
  home_server_.setPreempted(r, "cancelled");
  if (active_ == Active::kHome) active_ = Active::kNone;
  stopRobot();
}

void HomingNode::onMoveGoal() {
  const auto goal = move_server_.acceptNewGoal();
  const double now = ros::Time::now().toSec();
  if (active_ == Active::kHome && home_server_.isActive()) {
    homing_->cancel(now);
    view_graph_nav::HomeResult r;
    r.success = false;
    r.reason = "preempted";
    home_server_.setAborted(r, "preempted by a move goal");
  }
  std::string why;
  why = polarMotionProblem({goal->turn_rad, goal->distance_m});
  if (why.empty()) {
    sensorsReady(&why);
  }
  if (!why.empty()) {
    view_graph_nav::MoveResult r;
    r.success = false;
    r.message = why;
    ROS_WARN("homing: move goal rejected: %s", why.c_str());
    move_server_.setAborted(r, why);
    active_ = Active::kNone;
    stopRobot();
    return;
  }
  move_->start(now, odom_pose_, {goal->turn_rad, goal->distance_m});
  move_relative_.reset();
  move_last_odom_ = odom_pose_;
  move_max_odom_age_s_ = 0.0;
  active_ = Active::kMove;
}

void HomingNode::onMovePreempt() {
  move_->cancel();
  finishMove(false, false, "cancelled");
}

void HomingNode::finishMove(bool success, bool obstacle, const std::string& message) {
  view_graph_nav::MoveResult r;
  r.success = success;
  r.obstacle = obstacle;
  r.message = message;
  r.pose_change = toPose2DMsg(move_relative_.pose());
  r.pose_change_covariance = toArray9(move_relative_.covariance());
  if (move_server_.isPreemptRequested()) {
    move_server_.setPreempted(r, message);
  } else if (success) {
    move_server_.setSucceeded(r, message);
  } else {
    move_server_.setAborted(r, message);
  }
  active_ = Active::kNone;
  stopRobot();
}

void HomingNode::onControl(const ros::TimerEvent&) {
  const double now = ros::Time::now().toSec();
  try {
    if (active_ == Active::kHome && home_server_.isActive()) {
      const VelocityCommand cmd = homing_->update(now, odom_pose_, ir_, have_snapshot_ ? &snapshot_ : nullptr);
      const HomingStatus& s = homing_->status();
      if (homing_->finished()) {
        view_graph_nav::HomeResult r;
        r.success = s.state == HomingState::kSucceeded;
        r.reason = toString(s.reason);
        r.iterations = s.iterations;
        r.avoidance_episodes = s.avoidance_episodes;
        r.heading_offset_rad = s.heading_offset_rad;
        r.similarity = s.similarity();
        r.pose_change = toPose2DMsg(s.pose_change);
        r.pose_change_covariance = toArray9(s.pose_change_covariance);
        if (r.success) {
          home_server_.setSucceeded(r, s.message);
        } else {
          home_server_.setAborted(r, s.message);
        }
        active_ = Active::kNone;
        stopRobot();
        return;
      }
      publish(cmd);
      view_graph_nav::HomeFeedback f;
      f.iteration = s.iterations;
      f.similarity = s.last_similarity;
      f.home_direction_rad = s.home_vector.turn_rad;
      f.distance_ratio = s.has_estimate ? s.last_estimate.distance_ratio : 0.0;
      home_server_.publishFeedback(f);
      return;
    }
    if (active_ == Active::kMove && move_server_.isActive()) {
      move_relative_.addIncrement(arcIncrementBetween(move_last_odom_, odom_pose_));
      move_last_odom_ = odom_pose_;
      const bool was_turning = move_->status() == PolarMoveStatus::kTurning;
      move_max_odom_age_s_ = std::max(move_max_odom_age_s_, now - odom_stamp_s_);
      const VelocityCommand cmd = move_->update(now, odom_pose_, ir_);
      if (move_->finished()) {
        const PolarMoveStatus st = move_->status();
        if (st == PolarMoveStatus::kTimedOut) {  // where the time went, for the diagnosis of a slow move
          ROS_WARN("homing: move timed out after its %.1f s (sim) while %s, with %.3f m to go; odometry pose "
                   "(%.3f, %.3f, %.3f); turned for %.2f s; %d control steps, longest gap %.2f s; odometry up to "
                   "%.2f s old; line shifted %.3f m",
                   move_->timeout_s(), was_turning ? "turning" : "driving", move_->remaining_m(), odom_pose_.x,
                   odom_pose_.y, odom_pose_.theta, move_->turn_duration_s(), move_->updates(),
                   move_->longest_update_gap_s(), move_max_odom_age_s_, move_->deflected_m());
        }
        finishMove(st == PolarMoveStatus::kDone, st == PolarMoveStatus::kBlocked,
                   st == PolarMoveStatus::kDone      ? "done"
                   : st == PolarMoveStatus::kBlocked ? "stopped early: obstacle ahead"
                                                     : "timed out");
        return;
      }
      publish(cmd);
      view_graph_nav::MoveFeedback f;
      f.remaining_m = move_->remaining_m();
      move_server_.publishFeedback(f);
      return;
    }
  } catch (const std::exception& e) {
    ROS_ERROR("homing: control step failed: %s", e.what());
    if (home_server_.isActive()) {
      view_graph_nav::HomeResult r;
      r.reason = "error";
      home_server_.setAborted(r, e.what());
    }
    if (move_server_.isActive()) finishMove(false, false, e.what());
    active_ = Active::kNone;
  }
  // No goal active: keep the robot stopped (one zero command when a goal ends, then silence so that
  // other tools can drive the robot by hand).
  if (!stopped_) stopRobot();
}

}  // namespace vgn
