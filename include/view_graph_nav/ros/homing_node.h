// The homing node: the only publisher of cmd_vel. Serves the actions `home` (combined homing of
// Fig. 2 to a target snapshot or view-graph node) and `move` (the polar motion primitive), one goal at
// a time: a new goal on either preempts the running one; the robot stops when no goal is active.
#pragma once

#include <memory>
#include <optional>

#include <actionlib/server/simple_action_server.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include "view_graph_nav/HomeAction.h"
#include "view_graph_nav/IrReadings.h"
#include "view_graph_nav/MoveAction.h"
#include "view_graph_nav/Snapshot.h"
#include "view_graph_nav/motion/combined_homing.h"
#include "view_graph_nav/ros/homing_options.h"

namespace vgn {

class HomingNode {
 public:
  // Throws ConfigError / InvalidArgument on invalid options or robot file.
  HomingNode(const HomingNodeOptions& options, ros::NodeHandle nh);

 private:
  void onOdometry(const nav_msgs::Odometry& msg);
  void onIr(const view_graph_nav::IrReadings& msg);
  void onSnapshot(const view_graph_nav::Snapshot& msg);
  void onHomeGoal();
  void onHomePreempt();
  void onMoveGoal();
  void onMovePreempt();
  void onControl(const ros::TimerEvent& event);
  void publish(const VelocityCommand& command);
  void stopRobot();
  bool sensorsReady(std::string* why) const;
  // Validates a snapshot from a goal; returns false with the reason.
  bool checkTarget(const Snapshot& s, std::string* why) const;
  void finishMove(bool success, bool obstacle, const std::string& message);

  HomingNodeOptions options_;
  int pixels_ = 72;
  std::vector<IrSensorPlacement> sensors_;
  std::shared_ptr<const SnapshotHoming> method_;
  std::unique_ptr<CombinedHoming> homing_;
  std::unique_ptr<PolarMove> move_;
  PathIntegrator move_relative_;
  Pose2 move_last_odom_;
  double move_max_odom_age_s_ = 0.0;  // the oldest odometry a step of the current move used (sim time)

  ros::NodeHandle nh_;
  ros::Publisher cmd_pub_;
  ros::Subscriber odom_sub_;
  ros::Subscriber ir_sub_;
  ros::Subscriber snapshot_sub_;
  ros::Timer control_timer_;
  actionlib::SimpleActionServer<view_graph_nav::HomeAction> home_server_;
  actionlib::SimpleActionServer<view_graph_nav::MoveAction> move_server_;

  bool have_odom_ = false;
  Pose2 odom_pose_;
  double odom_stamp_s_ = 0.0;
  bool have_ir_ = false;
  IrReadings ir_;
  bool have_snapshot_ = false;
  StampedSnapshot snapshot_;
  enum class Active { kNone, kHome, kMove } active_ = Active::kNone;
  bool stopped_ = true;
};

}  // namespace vgn
