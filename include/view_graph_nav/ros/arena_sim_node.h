// The arena_sim node: steps the Box2D simulation at a fixed rate, publishes /clock, ground truth,
// wheel encoder increments and IR readings, and takes cmd_vel. See the README for its interface.
#pragma once

#include <map>
#include <memory>

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "view_graph_nav/SetPose.h"
#include "view_graph_nav/Snapshot.h"
#include "view_graph_nav/ros/arena_sim_options.h"
#include "view_graph_nav/sim/consumer_pacing.h"
#include "view_graph_nav/sim/simulation.h"

namespace vgn {

class ArenaSimNode {
 public:
  // Throws ConfigError / InvalidArgument when the options, the arena or the robot file are invalid.
  ArenaSimNode(const ArenaSimOptions& options, ros::NodeHandle nh, ros::NodeHandle private_nh);

  // Steps the simulation until ROS shuts down, pacing it by the real-time factor.
  void run();
  // One physics step with its publications and callbacks (exposed for tests).
  void stepOnce();

 private:
  void onCmdVel(const geometry_msgs::Twist& msg);
  bool onReset(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool onSetPose(view_graph_nav::SetPose::Request& req, view_graph_nav::SetPose::Response& res);
  void publishGroundTruth(const ros::Time& stamp);
  void publishArenaMarkers();
  // Holds the clock while a consumer lags (ConsumerPacer), spinning callbacks; logs the achieved
  // real-time factor now and then.
  void holdForConsumers();

  ArenaSimOptions options_;
  Arena arena_;
  std::unique_ptr<Simulation> sim_;
  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  ros::Publisher clock_pub_;
  ros::Publisher ground_truth_pub_;
  ros::Publisher encoders_pub_;
  ros::Publisher ir_pub_;
  ros::Publisher markers_pub_;
  ros::Subscriber cmd_vel_sub_;
  ros::Subscriber snapshot_sub_;
  ros::Subscriber odom_sub_;
  ConsumerPacer pacer_;
  double held_wall_s_ = 0.0;       // wall time the clock was held for consumers
  long holds_ = 0;
  std::map<std::string, long> holds_by_consumer_;  // holds by the consumer waited for (cmd_vel, snapshot, odom)
  long give_ups_ = 0;
  double next_report_sim_s_ = 60.0;  // sim time of the next real-time-factor log line
  ros::WallTime run_wall_start_;
  double run_sim_start_s_ = 0.0;
  ros::ServiceServer reset_srv_;
  ros::ServiceServer set_pose_srv_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  double last_command_time_s_ = -1e9;
  bool moving_ = false;
  long ground_truth_every_ = 1;
  Pose2 previous_pose_;
};

}  // namespace vgn
