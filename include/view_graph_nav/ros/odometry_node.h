// The odometry node: integrates wheel encoder increments, publishes nav_msgs/Odometry on `odom` with
// the covariance filled, and the tf odom → base_link.
#pragma once

#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>

#include "view_graph_nav/WheelEncoders.h"
#include "view_graph_nav/motion/encoder_stamps.h"
#include "view_graph_nav/motion/wheel_odometry.h"
#include "view_graph_nav/ros/odometry_options.h"

namespace vgn {

class OdometryNode {
 public:
  // Throws ConfigError / InvalidArgument on invalid options or robot file.
  OdometryNode(const OdometryOptions& options, ros::NodeHandle nh, ros::NodeHandle private_nh);

 private:
  void onEncoders(const view_graph_nav::WheelEncoders& msg);
  bool onReset(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void publish(const ros::Time& stamp);

  OdometryOptions options_;
  WheelOdometry odometry_;
  ros::Publisher odom_pub_;
  ros::Subscriber encoders_sub_;
  ros::ServiceServer reset_srv_;
  tf2_ros::TransformBroadcaster tf_;
  EncoderStampGate stamps_;
  unsigned long dropped_ = 0;
};

}  // namespace vgn
