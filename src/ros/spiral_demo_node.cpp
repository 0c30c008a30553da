#include "view_graph_nav/ros/spiral_demo_node.h"

#include <geometry_msgs/Twist.h>

#include "view_graph_nav/ros/conversions.h"

namespace vgn {

SpiralDemoNode::SpiralDemoNode(const SpiralDemoOptions& options, ros::NodeHandle nh) : options_(options) {
  arena_ = loadArena(options_.arena_file);
  const SpiralPath spiral(options_.start_radius_m, options_.turn_spacing_m, options_.max_radius_m);
  pursuit_ = std::make_unique<PurePursuit>(spiral.points(), options_.lookahead_m, options_.speed_m_per_s);
  record_.world_from_odom = arena_.start;
  cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 1);
  odom_sub_ = nh.subscribe("odom", 20, &SpiralDemoNode::onOdometry, this);
  gt_sub_ = nh.subscribe("base_pose_ground_truth", 20, &SpiralDemoNode::onGroundTruth, this);
  snapshot_sub_ = nh.subscribe("snapshot", 5, &SpiralDemoNode::onSnapshot, this);
  timer_ = nh.createTimer(ros::Duration(0.05), &SpiralDemoNode::onTimer, this);
  ROS_INFO("spiral_demo: spiral of %.2f m path (turn spacing %.2f m, radius %.2f..%.2f m) at %.3f m/s; results in %s",
           spiral.length_m(), options_.turn_spacing_m, options_.start_radius_m, options_.max_radius_m,
           options_.speed_m_per_s, options_.output_dir.c_str());
}

void SpiralDemoNode::onOdometry(const nav_msgs::Odometry& msg) {
  Pose2 pose;
  if (!fromPoseMsg(msg.pose.pose, &pose)) return;
  if (have_odom_) path_since_record_m_ += (pose.position() - odom_pose_.position()).norm();
  odom_pose_ = pose;
  have_odom_ = true;
  if (!finished_) record_.odometry.push_back({msg.header.stamp.toSec(), pose});
}

void SpiralDemoNode::onGroundTruth(const nav_msgs::Odometry& msg) {
  Pose2 pose;
  if (!fromPoseMsg(msg.pose.pose, &pose)) return;
  true_pose_ = pose;
  have_truth_ = true;
  if (!finished_) record_.ground_truth.push_back({msg.header.stamp.toSec(), pose});
}

void SpiralDemoNode::onSnapshot(const view_graph_nav::Snapshot& msg) {
  if (finished_ || !have_odom_ || !have_truth_) return;
  if (!record_.snapshots.empty() && path_since_record_m_ < options_.record_spacing_m) return;
  record_.snapshots.push_back({msg.header.stamp.toSec(), fromSnapshotMsg(msg), true_pose_, odom_pose_});
  path_since_record_m_ = 0.0;
}

void SpiralDemoNode::onTimer(const ros::TimerEvent& event) {
  if (finished_ || !have_odom_) return;
  const double now = event.current_real.toSec();
  if (start_time_s_ < 0.0) start_time_s_ = now;
  if (now - start_time_s_ > options_.time_limit_s) {
    finish("time limit reached");
    return;
  }
  const Twist2 cmd = pursuit_->command(odom_pose_);
  if (pursuit_->done()) {
    finish("spiral completed");
    return;
  }
  geometry_msgs::Twist twist;
  twist.linear.x = cmd.v_m_per_s;
  twist.angular.z = cmd.omega_rad_per_s;
  cmd_pub_.publish(twist);
}

void SpiralDemoNode::finish(const std::string& reason) {
  finished_ = true;
  cmd_pub_.publish(geometry_msgs::Twist());
  std::map<std::string, std::string> metadata{{"end", reason}};
  try {
    const SpiralRunSummary s = writeSpiralRunResults(arena_, record_, options_.output_dir, metadata);
    ROS_INFO("spiral_demo: %s after %.1f s: %.2f m driven, %zu snapshots, final odometry error %.1f cm / %.1f deg",
             reason.c_str(), s.duration_s, s.distance_m, s.snapshots, 100.0 * s.final_position_error_m,
             radToDeg(s.final_heading_error_rad));
    ROS_INFO("spiral_demo: results in %s", options_.output_dir.c_str());
  } catch (const std::exception& e) {
    ROS_ERROR("spiral_demo: cannot write the results: %s", e.what());
  }
  ros::shutdown();
}

}  // namespace vgn
