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
  double dt = 0.0;
  if (!have_stamp_) {
    // The first reading's duration is unknown; its increments are checked against a generous 0.1 s.
    dt = 0.1;
    have_stamp_ = true;
  } else if (stamp < last_stamp_) {
    ROS_WARN("odometry: wheel_encoders stamp %.3f is older than the previous %.3f (sim restarted?); resetting",
             stamp.toSec(), last_stamp_.toSec());
    odometry_.reset();
    last_stamp_ = stamp;
    publish(stamp);
    return;
  } else {
    dt = (stamp - last_stamp_).toSec();
    if (dt <= 0.0) dt = 1e-3;  // duplicate stamp: still integrate, checked against a short step
  }
  std::string why;
  if (!odometry_.addTicks(msg.left_ticks, msg.right_ticks, dt, &why)) {
    ROS_WARN_THROTTLE(1.0, "odometry: ignoring wheel_encoders at %.3f: %s", stamp.toSec(), why.c_str());
    last_stamp_ = stamp;
    return;
  }
  last_stamp_ = stamp;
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
  res.success = true;
  res.message = "odometry reset to the origin of " + options_.odom_frame;
  return true;
}

}  // namespace vgn
