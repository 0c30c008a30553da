// The exploration_client node of launch/exploration.launch: sends one `explore` goal with the launch's
// budgets, records meanwhile the true trajectory (base_pose_ground_truth, world frame), the estimate
// (map → odom from tf ⊕ odom) and the uncalibrated odometry, and the true pose of every node when it
// appears on the latched `view_graph`; when the goal ends it saves the mapper's graph (save_graph into
// output_dir/graph.yaml), reads it back as the record's graph and writes the same result folder as
// `vgn explore` (experiments/exploration_run.h). Ground truth is read only to evaluate.
#pragma once

#include <deque>
#include <mutex>
#include <optional>
#include <utility>

#include <actionlib/client/simple_action_client.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "view_graph_nav/ExploreAction.h"
#include "view_graph_nav/ViewGraph.h"
#include "view_graph_nav/experiments/exploration_run.h"
#include "view_graph_nav/ros/exploration_client_options.h"

namespace vgn {

class ExplorationClient {
 public:
  ExplorationClient(const ExplorationClientOptions& options, ros::NodeHandle nh);
  // The whole run; blocks (callbacks must be served by an AsyncSpinner). Returns false, after logging
  // why, when no result folder could be written.
  bool run();

 private:
  void onOdometry(const nav_msgs::Odometry& msg);
  void onGroundTruth(const nav_msgs::Odometry& msg);
  void onGraph(const view_graph_nav::ViewGraph& msg);
  void onFeedback(const view_graph_nav::ExploreFeedbackConstPtr& feedback);
  // map → odom now (identity, with a throttled warning, while there is none).
  Pose2 mapFromOdom();
  // The mapper's final graph: saved to output_dir/graph.yaml and read back.
  bool finalGraph(ViewGraph* graph);

  ExplorationClientOptions options_;
  double robot_radius_m_ = 0.0275;
  ros::NodeHandle nh_;
  ros::Subscriber odom_sub_;
  ros::Subscriber truth_sub_;
  ros::Subscriber graph_sub_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  actionlib::SimpleActionClient<view_graph_nav::ExploreAction> explore_;

  std::mutex mutex_;  // guards what the callbacks write
  ExplorationRecord record_;
  std::optional<Pose2> odom_;
  std::optional<Pose2> truth_;
  // Recent ground truth by stamp, so that each trajectory sample pairs odometry and truth of one instant
  // (the robot turns at up to 1.5 rad/s: one message of skew is degrees of heading error).
  std::deque<std::pair<double, Pose2>> recent_truth_;
  double next_sample_s_ = 0.0;
  bool sampling_ = false;
  bool have_world_from_map_ = false;
  int last_feedback_nodes_ = -1;
};

}  // namespace vgn
