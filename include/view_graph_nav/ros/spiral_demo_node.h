// The spiral_demo node (the foundation's demo driver): drives the spiral of Fig. 6 (right) by pure
// pursuit on the odometry estimate, publishing cmd_vel; records snapshots every record_spacing_m of
// path, the true and the odometry trajectories; at the end writes the result folder and shuts down.
// It reads ground truth only to evaluate and draw, never to steer.
#pragma once

#include <memory>

#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include "view_graph_nav/Snapshot.h"
#include "view_graph_nav/experiments/spiral.h"
#include "view_graph_nav/experiments/spiral_run.h"
#include "view_graph_nav/ros/spiral_demo_options.h"

namespace vgn {

class SpiralDemoNode {
 public:
  SpiralDemoNode(const SpiralDemoOptions& options, ros::NodeHandle nh);
  bool finished() const { return finished_; }

 private:
  void onOdometry(const nav_msgs::Odometry& msg);
  void onGroundTruth(const nav_msgs::Odometry& msg);
  void onSnapshot(const view_graph_nav::Snapshot& msg);
  void onTimer(const ros::TimerEvent& event);
  void finish(const std::string& reason);

  SpiralDemoOptions options_;
  Arena arena_;
  std::unique_ptr<PurePursuit> pursuit_;
  SpiralRunRecord record_;
  ros::Publisher cmd_pub_;
  ros::Subscriber odom_sub_;
  ros::Subscriber gt_sub_;
  ros::Subscriber snapshot_sub_;
  ros::Timer timer_;
  bool have_odom_ = false;
  bool have_truth_ = false;
  Pose2 odom_pose_;
  Pose2 true_pose_;
  double path_since_record_m_ = 0.0;
  Pose2 last_odom_for_path_;
  double start_time_s_ = -1.0;
  bool finished_ = false;
};

}  // namespace vgn
