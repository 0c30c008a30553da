// The reconstruction_driver node: the trajectory-reconstruction experiment of §5.1 through the ROS
// nodes. It drives the spiral of Fig. 6 (right) with the homing node's `move` action, records a node at
// every waypoint (snapshot, odometry pose, the move's relative pose change), adds the nodes and the
// odometry relations to graph_mapper as they come (so rviz shows the graph growing), computes the
// vision links from the stored snapshots, sends condition d's link measurements to the mapper and asks
// it to optimise; then evaluates the four conditions on the recorded data (experiments/
// trajectory_reconstruction.h) and the mapper's own solution, writes the result folder and shuts down.
// Ground truth is read only to evaluate.
#pragma once

#include <mutex>
#include <optional>

#include <actionlib/client/simple_action_client.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include "view_graph_nav/MoveAction.h"
#include "view_graph_nav/Snapshot.h"
#include "view_graph_nav/ros/reconstruction_driver_options.h"

namespace vgn {

class ReconstructionDriver {
 public:
  ReconstructionDriver(const ReconstructionDriverOptions& options, ros::NodeHandle nh);
  // The whole experiment; blocks (callbacks must be served by an AsyncSpinner). Returns false, after
  // logging why, when it could not complete; the result folder is written whenever nodes were recorded.
  bool run();

 private:
  void onOdometry(const nav_msgs::Odometry& msg);
  void onGroundTruth(const nav_msgs::Odometry& msg);
  void onSnapshot(const view_graph_nav::Snapshot& msg);
  // Waits (sim time) until a snapshot stamped after `after` arrives; with it, the latest odometry and truth.
  bool captureNode(const ros::Time& after, ReconstructionNode* node, Eigen::Matrix3d* odometry_covariance);
  bool addNodeToMapper(const ReconstructionNode& node, const Eigen::Matrix3d& odometry_covariance);
  bool addTriplet(const TripletMeasurement& t);
  bool addHeading(const HeadingMeasurement& h);

  ReconstructionDriverOptions options_;
  Arena arena_;
  int pixels_ = 72;
  ros::NodeHandle nh_;
  ros::Subscriber odom_sub_;
  ros::Subscriber truth_sub_;
  ros::Subscriber snapshot_sub_;
  actionlib::SimpleActionClient<view_graph_nav::MoveAction> move_;

  std::mutex mutex_;
  std::optional<nav_msgs::Odometry> odom_;
  std::optional<nav_msgs::Odometry> truth_;
  std::optional<view_graph_nav::Snapshot> snapshot_;
};

}  // namespace vgn
