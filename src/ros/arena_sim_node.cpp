#include "view_graph_nav/ros/arena_sim_node.h"

#include <cmath>

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosgraph_msgs/Clock.h>
#include <visualization_msgs/MarkerArray.h>

#include "view_graph_nav/IrReadings.h"
#include "view_graph_nav/WheelEncoders.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/ros/conversions.h"

namespace vgn {

namespace {
constexpr double kMaxCatchUpS = 0.02;  // wall seconds of lateness the pacing may catch up by running faster
}  // namespace

ArenaSimNode::ArenaSimNode(const ArenaSimOptions& options, ros::NodeHandle nh, ros::NodeHandle private_nh)
    : options_(options),
      nh_(nh),
      private_nh_(private_nh),
      pacer_({options.hold_for_consumers, options.max_command_lag_s, options.max_stamp_lag_s},
             {"snapshot", "odom"}) {
  arena_ = loadArena(options_.arena_file);
  const RobotDescription robot = loadRobotDescription(options_.robot_file);
  validateArena(arena_, options_.arena_file, robot.drive.body_radius_m);
  SimulationOptions sim_options;
  sim_options.step_s = options_.step_s;
  sim_options.encoder_rate_hz = options_.encoder_rate_hz;
  sim_options.ir_rate_hz = options_.ir_rate_hz;
  sim_options.seed = options_.seed;
  sim_ = std::make_unique<Simulation>(arena_, robot, sim_options);
  ground_truth_every_ = std::max(1L, std::lround(1.0 / (options_.ground_truth_rate_hz * options_.step_s)));
  previous_pose_ = sim_->pose();

  clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  ground_truth_pub_ = nh_.advertise<nav_msgs::Odometry>("base_pose_ground_truth", 100);
  encoders_pub_ = nh_.advertise<view_graph_nav::WheelEncoders>("wheel_encoders", 500);
  ir_pub_ = nh_.advertise<view_graph_nav::IrReadings>("ir", 50);
  markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("arena_markers", 1, /*latch=*/true);
  cmd_vel_sub_ = nh_.subscribe("cmd_vel", 10, &ArenaSimNode::onCmdVel, this);
  if (options_.hold_for_consumers) {
    snapshot_sub_ = nh_.subscribe<view_graph_nav::Snapshot>(
        "snapshot", 5, [this](const view_graph_nav::Snapshot::ConstPtr& m) { pacer_.onStamp(0, m->header.stamp.toSec()); });
    odom_sub_ = nh_.subscribe<nav_msgs::Odometry>(
        "odom", 50, [this](const nav_msgs::Odometry::ConstPtr& m) { pacer_.onStamp(1, m->header.stamp.toSec()); });
  }
  reset_srv_ = private_nh_.advertiseService("reset", &ArenaSimNode::onReset, this);
  set_pose_srv_ = private_nh_.advertiseService("set_pose", &ArenaSimNode::onSetPose, this);

  if (options_.publish_world_to_map) {
    geometry_msgs::TransformStamped t;
    t.header.stamp = ros::Time(0.0);
    t.header.frame_id = options_.world_frame;
    t.child_frame_id = options_.map_frame;
    t.transform = toTransformMsg(arena_.start);
    static_tf_.sendTransform(t);
  }
  publishArenaMarkers();
  ROS_INFO("arena_sim: arena '%s' (%.2f x %.2f m, %zu obstacles), step %.4f s, real-time factor %g, seed %lu",
           arena_.name.c_str(), arena_.width_m, arena_.height_m, arena_.obstacles.size(), options_.step_s,
           options_.real_time_factor, static_cast<unsigned long>(options_.seed));
}

void ArenaSimNode::onCmdVel(const geometry_msgs::Twist& msg) {
  const double values[] = {msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y, msg.angular.z};
  for (double v : values) {
    if (!std::isfinite(v)) {
      ROS_WARN_THROTTLE(1.0, "arena_sim: ignoring cmd_vel with a non-finite value (linear %g %g %g, angular %g %g %g)",
                        msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y, msg.angular.z);
      return;
    }
  }
  sim_->setCommand(msg.linear.x, msg.angular.z);
  pacer_.onCommand(sim_->time_s(), msg.linear.x != 0.0 || msg.angular.z != 0.0);
  last_command_time_s_ = sim_->time_s();
  moving_ = true;
}

bool ArenaSimNode::onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::string why;
  sim_->setCommand(0.0, 0.0);
  res.success = sim_->setPose(arena_.start, &why);
  res.message = res.success ? "robot back at the arena's start pose" : "cannot reset: " + why;
  pacer_.reset();
  previous_pose_ = sim_->pose();
  return true;
}

bool ArenaSimNode::onSetPose(view_graph_nav::SetPose::Request& req, view_graph_nav::SetPose::Response& res) {
  Pose2 pose;
  std::string why;
  if (!fromPose2DMsg(req.pose, &pose, &why)) {
    res.success = false;
    res.message = "pose: " + why;
    return true;
  }
  res.success = sim_->setPose(pose, &why);
  res.message = res.success ? "teleported" : why;
  if (res.success) {
    sim_->setCommand(0.0, 0.0);
    previous_pose_ = sim_->pose();
  }
  return true;
}

void ArenaSimNode::publishGroundTruth(const ros::Time& stamp) {
  nav_msgs::Odometry msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = options_.world_frame;
  msg.child_frame_id = options_.base_frame;
  const Pose2 pose = sim_->pose();
  msg.pose.pose = toPoseMsg(pose);
  const WheelSpeeds w = sim_->world().wheelSpeeds();
  msg.twist.twist.linear.x = 0.5 * (w.left_m_per_s + w.right_m_per_s);
  msg.twist.twist.angular.z = (w.right_m_per_s - w.left_m_per_s) / sim_->robot().drive.wheel_base_m;
  // Ground truth is exact: zero covariance on the estimated axes.
  msg.pose.covariance = toCovariance6(Eigen::Matrix3d::Zero());
  msg.twist.covariance = toCovariance6(Eigen::Matrix3d::Zero());
  ground_truth_pub_.publish(msg);
}

void ArenaSimNode::stepOnce() {
  ros::spinOnce();
  if (moving_ && sim_->time_s() - last_command_time_s_ > options_.cmd_vel_timeout_s) {
    sim_->setCommand(0.0, 0.0);
    moving_ = false;
  }
  SimulationStep out;
  sim_->step(&out);
  const ros::Time stamp(sim_->time_s());

  rosgraph_msgs::Clock clock;
  clock.clock = stamp;
  clock_pub_.publish(clock);

  if (out.encoders_due) {
    view_graph_nav::WheelEncoders msg;
    msg.header.stamp = stamp;
    msg.header.frame_id = options_.base_frame;
    msg.left_ticks = out.ticks.left;
    msg.right_ticks = out.ticks.right;
    encoders_pub_.publish(msg);
  }
  if (out.ir_due) {
    view_graph_nav::IrReadings msg;
    msg.header.stamp = stamp;
    msg.header.frame_id = options_.base_frame;
    msg.values = out.ir;
    ir_pub_.publish(msg);
  }
  if (sim_->steps() % ground_truth_every_ == 0) publishGroundTruth(stamp);
}

void ArenaSimNode::run() {
  const ros::WallTime wall_start = ros::WallTime::now();
  const double sim_start = sim_->time_s();
  run_wall_start_ = wall_start;
  run_sim_start_s_ = sim_start;
  next_report_sim_s_ = sim_start + 60.0;
  // The schedule: sim time s is due at pace_origin + s / RTF. Time lost (holding the clock for
  // consumers, or a step that ran late) moves the origin instead of being caught up in a burst at full
  // speed, which is exactly what the lagging consumers could not follow.
  ros::WallTime pace_origin = wall_start;
  double pace_sim_origin = sim_start;
  while (ros::ok()) {
    stepOnce();
    const ros::WallTime before_hold = ros::WallTime::now();
    holdForConsumers();
    if (options_.real_time_factor > 0.0) {
      const ros::WallTime now = ros::WallTime::now();
      pace_origin += now - before_hold;  // no catch-up for time spent holding
      const ros::WallTime due =
          pace_origin + ros::WallDuration((sim_->time_s() - pace_sim_origin) / options_.real_time_factor);
      const ros::WallDuration wait = due - now;
      if (wait > ros::WallDuration(0.0)) {
        wait.sleep();
      } else if (wait < ros::WallDuration(-kMaxCatchUpS)) {  // late: restart the schedule from here
        pace_origin = now;
        pace_sim_origin = sim_->time_s();
      }
    }
  }
}

void ArenaSimNode::holdForConsumers() {
  const double now = sim_->time_s();
  if (const std::string waited = pacer_.waitingFor(now); !waited.empty()) {
    ++holds_;
    ++holds_by_consumer_[waited];
    const ros::WallTime start = ros::WallTime::now();
    while (ros::ok() && !pacer_.waitingFor(now).empty()) {
      if ((ros::WallTime::now() - start).toSec() > options_.consumer_wait_s) {
        ++give_ups_;
        ROS_WARN_THROTTLE(10.0, "arena_sim: %s did not catch up within %.1f s wall; not waiting for it until it "
                          "reports again (%ld give-ups)", pacer_.giveUp(now).c_str(), options_.consumer_wait_s,
                          give_ups_);
        break;
      }
      ros::WallDuration(0.0005).sleep();
      ros::spinOnce();
    }
    held_wall_s_ += (ros::WallTime::now() - start).toSec();
  }
  if (now >= next_report_sim_s_) {
    const double wall = (ros::WallTime::now() - run_wall_start_).toSec();
    const double sim = now - run_sim_start_s_;
    if (wall > 0.0) {
      std::string by;  // which consumer each hold waited for first
      for (const auto& [name, count] : holds_by_consumer_) by += (by.empty() ? "" : ", ") + name + " " + std::to_string(count);
      ROS_INFO("arena_sim: sim %.0f s in %.1f s wall: real-time factor %.2f (target %g); clock held %ld times (%s), "
               "%.1f s wall, for lagging consumers; %ld give-ups", sim, wall, sim / wall, options_.real_time_factor,
               holds_, by.empty() ? "none" : by.c_str(), held_wall_s_, give_ups_);
    }
    next_report_sim_s_ = now + 60.0;
  }
}

void ArenaSimNode::publishArenaMarkers() {
  visualization_msgs::MarkerArray array;
  const ros::Time stamp(0.0);
  auto grey = [](double reflectance, visualization_msgs::Marker* m) {
    m->color.r = m->color.g = m->color.b = static_cast<float>(0.15 + 0.8 * reflectance);
    m->color.a = 1.0f;
  };
  int id = 0;
  // The wall: four thin boxes.
  const double t = 0.01;
  const double w = arena_.width_m;
  const double h = arena_.height_m;
  const double wall_x[4] = {0.0, 0.0, -w / 2 - t / 2, w / 2 + t / 2};
  const double wall_y[4] = {-h / 2 - t / 2, h / 2 + t / 2, 0.0, 0.0};
  const double wall_sx[4] = {w + 2 * t, w + 2 * t, t, t};
  const double wall_sy[4] = {t, t, h, h};
  for (int i = 0; i < 4; ++i) {
    visualization_msgs::Marker m;
    m.header.frame_id = options_.world_frame;
    m.header.stamp = stamp;
    m.ns = "wall";
    m.id = id++;
    m.type = visualization_msgs::Marker::CUBE;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.position.x = wall_x[i];
    m.pose.position.y = wall_y[i];
    m.pose.position.z = arena_.wall_height_m / 2;
    m.pose.orientation.w = 1.0;
    m.scale.x = wall_sx[i];
    m.scale.y = wall_sy[i];
    m.scale.z = arena_.wall_height_m;
    grey(arena_.wall.reflectance, &m);
    m.color.a = 0.5f;
    array.markers.push_back(m);
  }
  id = 0;
  for (const Obstacle& o : arena_.obstacles) {
    visualization_msgs::Marker m;
    m.header.frame_id = options_.world_frame;
    m.header.stamp = stamp;
    m.ns = "obstacles";
    m.id = id++;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    const double reflectance = o.surface.patterned() ? o.surface.stripes.front() : o.surface.reflectance;
    grey(reflectance, &m);
    if (o.shape == ObstacleShape::kCircle) {
      m.type = visualization_msgs::Marker::CYLINDER;
      m.pose.position.x = o.center_m.x();
      m.pose.position.y = o.center_m.y();
      m.pose.position.z = o.height_m / 2;
      m.scale.x = m.scale.y = 2 * o.radius_m;
      m.scale.z = o.height_m;
    } else {
      // A prism: side faces and top as triangles.
      m.type = visualization_msgs::Marker::TRIANGLE_LIST;
      m.scale.x = m.scale.y = m.scale.z = 1.0;
      const auto& v = o.vertices_m;
      auto point = [](const Eigen::Vector2d& p, double z) {
        geometry_msgs::Point q;
        q.x = p.x();
        q.y = p.y();
        q.z = z;
        return q;
      };
      for (std::size_t i = 0; i < v.size(); ++i) {
        const Eigen::Vector2d& a = v[i];
        const Eigen::Vector2d& b = v[(i + 1) % v.size()];
        for (const auto& p : {point(a, 0), point(b, 0), point(b, o.height_m), point(a, 0), point(b, o.height_m),
                              point(a, o.height_m)}) {
          m.points.push_back(p);
        }
        if (i >= 1 && i + 1 < v.size()) {
          for (const auto& p : {point(v[0], o.height_m), point(a, o.height_m), point(b, o.height_m)}) {
            m.points.push_back(p);
          }
        }
      }
    }
    array.markers.push_back(m);
  }
  markers_pub_.publish(array);
}

}  // namespace vgn
