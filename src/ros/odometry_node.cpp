#include "view_graph_nav/ros/odometry_node.h"

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>

#include "view_graph_nav/ros/conversions.h"
#include "view_graph_nav/robot/robot_description.h"

namespace vgn {

OdometryNode::OdometryNode(const OdometryOptions& options, ros::NodeHandle nh, ros::NodeHandle private_nh)
    : options_(options),
      odometry_(loadRobotDescription(options.robot_file).drive, options.integrator,
                options.max_plausible_wheel_speed_m_per_s) {
  odom_pub_ = nh.advertise<nav_msgs::Odometry>("odom", 100);
  encoders_sub_ = nh.subscribe("wheel_encoders", 1000, &OdometryNode::onEncoders, this);
  reset_srv_ = private_nh.advertiseService("reset", &OdometryNode::onReset, this);
  ROS_INFO("odometry: alphas %g %g %g %g, segments of %.3f m / %.1f deg", options_.integrator.model.alpha1,
           options_.integrator.model.alpha2, options_.integrator.model.alpha3, options_.integrator.model.alpha4,
           options_.integrator.segment_length_m, radToDeg(options_.integrator.segment_angle_rad));
}

void OdometryNode::onEncoders(const view_graph_nav::WheelEncoders& msg) {
  const ros::Time stamp = msg.header.stamp;
  const EncoderStampDecision d = stamps_.decide(stamp.toSec(), ros::Time::now().toSec());
  switch (d.verdict) {
    case EncoderStampVerdict::kDropOld:
      ++dropped_;
      ROS_WARN_THROTTLE(5.0, "odometry: dropping wheel_encoders stamped %.3f, not after the last used one "
                        "(duplicate or out of order; %lu dropped so far)", stamp.toSec(), dropped_);
      return;
    case EncoderStampVerdict::kDropFuture:
      ++dropped_;
      ROS_WARN_THROTTLE(5.0, "odometry: dropping wheel_encoders stamped %.3f, more than %.1f s ahead of the clock "
                        "%.3f (%lu dropped so far)", stamp.toSec(), EncoderStampOptions{}.max_future_s,
                        ros::Time::now().toSec(), dropped_);
      return;
    case EncoderStampVerdict::kReset:
      ROS_WARN("odometry: the clock went backwards (simulator restarted?); odometry reset to the origin of %s",
               options_.odom_frame.c_str());
      odometry_.reset();
      break;
    case EncoderStampVerdict::kUse:
      break;
  }
  std::string why;
  if (!odometry_.addTicks(msg.left_ticks, msg.right_ticks, d.check_step_s, &why)) {
    ROS_WARN_THROTTLE(1.0, "odometry: ignoring wheel_encoders at %.3f: %s", stamp.toSec(), why.c_str());
    return;
  }
  stamps_.used(stamp.toSec());
  publish(stamp);
}

void OdometryNode::publish(const ros::Time& stamp) {
  const Pose2 pose = odometry_.pose();
  nav_msgs::Odometry msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = options_.odom_frame;
  msg.child_frame_id = options_.base_frame;
  msg.pose.pose = toPoseMsg(pose);
  msg.pose.covariance = toCovariance6(odometry_.covariance());
  msg.twist.twist.linear.x = odometry_.linearVelocity_m_per_s();
  msg.twist.twist.angular.z = odometry_.angularVelocity_rad_per_s();
  msg.twist.covariance = toCovariance6(odometry_.twistCovariance());
  odom_pub_.publish(msg);
  if (options_.publish_tf) {
    geometry_msgs::TransformStamped t;
    t.header = msg.header;
    t.child_frame_id = options_.base_frame;
    t.transform = toTransformMsg(pose);
    tf_.sendTransform(t);
  }
}

bool OdometryNode::onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  odometry_.reset();
  stamps_.reset();
  ROS_INFO("odometry: reset on request");
  res.success = true;
  res.message = "odometry reset to the origin of " + options_.odom_frame;
  return true;
}

}  // namespace vgn
