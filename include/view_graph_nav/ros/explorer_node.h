// The explorer node: the exploration planner of §4 (exploration/exploration_planner.h) driven through
// the other nodes' interfaces — the homing node's `move` and `home` actions, graph_mapper's services
// (RosMapperClient), `snapshot` and `odom`. Its own interface is the `explore` action: the goal's
// budgets, feedback per step, the end reason as the result. Cancelling pauses (the running move or
// trial is cancelled and the robot stops); a new goal resumes from the mapper's current graph, also
// after load_graph (the planner re-localises on it). Publishes `route` (nav_msgs/Path in map), `~state`
// (one line) and `~focus_region` (an ellipse marker) for rviz. See the README for the interface.
// The `navigate` action (explorer_navigate.cpp) follows a route on the learned graph with the
// RouteFollower (exploration/route_follower.h), through the same actions and services; it publishes the
// first plan on `route` and the current replanned route on `route_replanned`. One goal of either action
// runs at a time: the other is refused with `busy`.
//
// Threads: the action's execute callback runs the whole exploration loop and is the only caller of the
// planner and the mapper client; the subscriber callbacks (an AsyncSpinner in main) only queue odometry
// and keep the latest snapshot.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <actionlib/client/simple_action_client.h>
#include <actionlib/server/simple_action_server.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/Header.h>

#include "view_graph_nav/ExploreAction.h"
#include "view_graph_nav/HomeAction.h"
#include "view_graph_nav/IrReadings.h"
#include "view_graph_nav/MoveAction.h"
#include "view_graph_nav/NavigateAction.h"
#include "view_graph_nav/Snapshot.h"
#include "view_graph_nav/exploration/exploration_planner.h"
#include "view_graph_nav/exploration/route_follower.h"
#include "view_graph_nav/ros/explorer_options.h"
#include "view_graph_nav/ros/ros_mapper_client.h"

namespace vgn {

class ExplorerNode {
 public:
  // Throws InvalidArgument on invalid options (parseExplorerNodeOptions refuses them first).
  ExplorerNode(const ExplorerNodeOptions& options, ros::NodeHandle nh, ros::NodeHandle private_nh);
  ~ExplorerNode();

 private:
  struct StampedOdometry {
    double t_s = 0.0;
    Pose2 pose;
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  };
  struct View {
    double t_s = 0.0;
    Snapshot snapshot;
  };
  // How a wait or an action ended.
  enum class Outcome { kDone, kPaused, kShutdown };

  void onOdometry(const nav_msgs::Odometry& msg);
  void onIr(const view_graph_nav::IrReadings& msg);
  void onSnapshot(const view_graph_nav::Snapshot& msg);
  void execute(const view_graph_nav::ExploreGoalConstPtr& goal);
  // The exploration loop of one goal; returns the result to end the goal with.
  view_graph_nav::ExploreResult explore(const view_graph_nav::ExploreGoal& goal);

  // Waits until the action servers and the mapper's services answer (logging, throttled, meanwhile).
  Outcome waitForPeers();
  // The start of a goal of either action: waitForPeers, a fresh graph, odometry queued from now on, and
  // the settled view (settledView).
  Outcome beginGoal(View* view, bool* missing);
  // Feeds the queued odometry to the planner; returns the latest.
  std::optional<StampedOdometry> drainOdometry();
  // Waits settle_s (sim time), then for a snapshot stamped after that; *view is the latest one.
  Outcome settledView(View* view, bool* missing);
  // A new snapshot since the one stamped `after_s`, if any.
  std::optional<View> newView(double after_s);
  Outcome runMove(const ExplorationRequest& request, MoveResult* result);
  Outcome runHome(const ExplorationRequest& request, HomeResult* result);
  // Sleeps (wall) a little waiting for a callback; false when the goal must stop (pause or shutdown).
  bool tick(Outcome* why);

  void publishState(bool feedback);
  // ~node_states: the planner's view of every node (extendable / dead end / closed) for rviz.
  void publishNodeStates(const ViewGraph& graph, const std_msgs::Header& header);

  // The navigate action (explorer_navigate.cpp).
  void executeNavigate(const view_graph_nav::NavigateGoalConstPtr& goal);
  view_graph_nav::NavigateResult navigate(const view_graph_nav::NavigateGoal& goal);
  view_graph_nav::NavigateResult navigateResult(const std::string& reason) const;
  void publishNavigation(bool feedback);
  void cancelHomeIfRunning();
  view_graph_nav::ExploreResult result(bool success, const std::string& end_reason) const;

  ExplorerNodeOptions options_;
  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  RosMapperClient mapper_;
  ExplorationPlanner planner_;
  ros::Subscriber odom_sub_;
  ros::Subscriber snapshot_sub_;
  ros::Subscriber ir_sub_;
  ros::Publisher route_pub_;
  ros::Publisher state_pub_;
  ros::Publisher focus_pub_;
  ros::Publisher node_states_pub_;
  actionlib::SimpleActionClient<view_graph_nav::MoveAction> move_;
  actionlib::SimpleActionClient<view_graph_nav::HomeAction> home_;
  std::unique_ptr<actionlib::SimpleActionServer<view_graph_nav::ExploreAction>> server_;
  RouteFollower follower_;
  ros::Publisher replanned_pub_;
  std::unique_ptr<actionlib::SimpleActionServer<view_graph_nav::NavigateAction>> navigate_server_;
  std::atomic<bool> busy_{false};  // an explore or navigate goal runs
  bool navigating_ = false;        // execute-thread state: odometry goes to the follower
  NodeId navigate_last_node_ = -1; // where the last navigate goal left the robot (recalibrated there)

  std::mutex mutex_;  // guards the members below, written by the subscriber callbacks
  std::condition_variable changed_;
  bool exploring_ = false;
  std::deque<StampedOdometry> odometry_;
  std::optional<StampedOdometry> latest_odometry_;
  std::optional<View> latest_view_;
  std::optional<std::vector<std::uint16_t>> latest_ir_;
  bool warned_bad_odometry_ = false;

  // Execute-thread state.
  ros::WallTime last_state_;
  std::string last_state_line_;
};

}  // namespace vgn
