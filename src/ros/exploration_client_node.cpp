#include "view_graph_nav/ros/exploration_client_node.h"

#include <cmath>
#include <filesystem>

#include <geometry_msgs/TransformStamped.h>

#include "view_graph_nav/GraphFile.h"
#include "view_graph_nav/graph/view_graph_io.h"
#include "view_graph_nav/ros/conversions.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/robot/robot_description.h"

namespace vgn {

ExplorationClient::ExplorationClient(const ExplorationClientOptions& options, ros::NodeHandle nh)
    : options_(options), nh_(nh), tf_listener_(tf_buffer_), explore_(nh, "explore", true) {
  robot_radius_m_ = loadRobotDescription(options_.robot_file).drive.body_radius_m;
  record_.arena = loadArena(options_.arena_file, robot_radius_m_);
  record_.seed = options_.seed;
  odom_sub_ = nh_.subscribe("odom", 50, &ExplorationClient::onOdometry, this);
  truth_sub_ = nh_.subscribe("base_pose_ground_truth", 50, &ExplorationClient::onGroundTruth, this);
  graph_sub_ = nh_.subscribe("view_graph", 5, &ExplorationClient::onGraph, this);
}

void ExplorationClient::onOdometry(const nav_msgs::Odometry& msg) {
  Pose2 p;
  if (!fromPoseMsg(msg.pose.pose, &p)) return;
  const double t_s = msg.header.stamp.toSec();
  bool sample = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    odom_ = p;
    sample = sampling_ && t_s >= next_sample_s_;
  }
  if (!sample) return;
  const Pose2 map_from_odom = mapFromOdom();
  std::lock_guard<std::mutex> lock(mutex_);
  // The ground truth stamped nearest to this odometry message (both come from the same physics steps).
  const std::pair<double, Pose2>* nearest = nullptr;
  for (const auto& stamped : recent_truth_) {
    if (!nearest || std::abs(stamped.first - t_s) < std::abs(nearest->first - t_s)) nearest = &stamped;
  }
  if (!nearest || std::abs(nearest->first - t_s) > 0.011) return;  // try the next message
  record_.trajectory_truth.push_back({t_s, nearest->second});
  record_.trajectory_estimated.push_back({t_s, compose(map_from_odom, p)});
  record_.trajectory_uncalibrated.push_back({t_s, p});
  next_sample_s_ = t_s + options_.trajectory_sample_s;
}

void ExplorationClient::onGroundTruth(const nav_msgs::Odometry& msg) {
  Pose2 p;
  if (!fromPoseMsg(msg.pose.pose, &p)) return;
  const double t_s = msg.header.stamp.toSec();
  std::lock_guard<std::mutex> lock(mutex_);
  if (truth_) record_.distance_m += (p.position() - truth_->position()).norm();
  truth_ = p;
  recent_truth_.emplace_back(t_s, p);
  while (!recent_truth_.empty() && recent_truth_.front().first < t_s - 2.0) recent_truth_.pop_front();
}

void ExplorationClient::onGraph(const view_graph_nav::ViewGraph& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!truth_ || !have_world_from_map_) return;
  // A node is recorded with the robot at rest: its true pose is the latest ground truth. A graph with
  // fewer nodes (load_graph) does not renumber the nodes recorded so far.
  while (record_.node_truth.size() < msg.nodes.size()) record_.node_truth.push_back(*truth_);
}

void ExplorationClient::onFeedback(const view_graph_nav::ExploreFeedbackConstPtr& f) {
  if (f->nodes == last_feedback_nodes_) return;
  last_feedback_nodes_ = f->nodes;
  ROS_INFO("exploration_client: %d nodes, %d edges, %.2f m^2 covered (%s)", f->nodes, f->edges,
           f->coverage_estimate_m2, f->step.c_str());
}

Pose2 ExplorationClient::mapFromOdom() {
  Pose2 map_from_odom;
  try {
    const geometry_msgs::TransformStamped t =
        tf_buffer_.lookupTransform(options_.map_frame, options_.odom_frame, ros::Time(0));
    geometry_msgs::Pose p;
    p.position.x = t.transform.translation.x;
    p.position.y = t.transform.translation.y;
    p.orientation = t.transform.rotation;
    fromPoseMsg(p, &map_from_odom);
  } catch (const std::exception& e) {
    ROS_WARN_THROTTLE(5.0, "exploration_client: no %s -> %s yet (%s); identity assumed", options_.map_frame.c_str(),
                      options_.odom_frame.c_str(), e.what());
  }
  return map_from_odom;
}

bool ExplorationClient::finalGraph(ViewGraph* graph) {
  const std::string path = options_.output_dir + "/graph.yaml";
  view_graph_nav::GraphFile srv;
  srv.request.path = path;
  if (!ros::service::waitForService(options_.save_graph_service, ros::Duration(options_.server_wait_s)) ||
      !ros::service::call(options_.save_graph_service, srv)) {
    ROS_ERROR("exploration_client: %s did not answer", options_.save_graph_service.c_str());
    return false;
  }
  if (!srv.response.success) {
    ROS_ERROR("exploration_client: %s refused: %s", options_.save_graph_service.c_str(), srv.response.message.c_str());
    return false;
  }
  try {
    *graph = loadViewGraph(path);
  } catch (const std::exception& e) {
    ROS_ERROR("exploration_client: the saved graph does not load: %s", e.what());
    return false;
  }
  return true;
}

bool ExplorationClient::run() {
  std::filesystem::create_directories(options_.output_dir);
  if (!explore_.waitForServer(ros::Duration(options_.server_wait_s))) {
    ROS_ERROR("exploration_client: the explore action is not there after %.0f s", options_.server_wait_s);
    return false;
  }
  // The start: odometry and the map start at the robot's start pose (world = start ⊕ map).
  const ros::WallTime wall_start = ros::WallTime::now();
  while (ros::ok()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (odom_ && truth_) {
        record_.world_from_map = compose(*truth_, inverse(*odom_));
        have_world_from_map_ = true;
        break;
      }
    }
    ros::WallDuration(0.01).sleep();
  }
  view_graph_nav::ExploreGoal goal;
  goal.max_nodes = options_.max_nodes;
  goal.max_time_s = options_.max_time_s;
  const double start_s = ros::Time::now().toSec();
  explore_.sendGoal(goal, {}, {}, [this](const view_graph_nav::ExploreFeedbackConstPtr& f) { onFeedback(f); });
  ROS_INFO("exploration_client: explore goal sent (max_nodes %d, max_time_s %.0f); results in %s", goal.max_nodes,
           goal.max_time_s, options_.output_dir.c_str());
  {
    std::lock_guard<std::mutex> lock(mutex_);
    next_sample_s_ = start_s;
    sampling_ = true;  // from now on onOdometry samples the trajectories
  }
  const double safety_net_s = safetyNetS(options_.sim_time_limit_s, options_.max_time_s);
  bool safety_net = false;
  while (ros::ok() && !explore_.getState().isDone()) {
    const double now_s = ros::Time::now().toSec();
    if (now_s - start_s > safety_net_s) {
      ROS_WARN("exploration_client: sim time limit %.0f s reached; cancelling the goal", safety_net_s);
      explore_.cancelGoal();
      explore_.waitForResult(ros::Duration(30.0));
      safety_net = true;
      break;
    }
    ros::WallDuration(0.01).sleep();
  }
  if (!ros::ok()) return false;
  const auto result = explore_.getResult();
  ExplorationRecord record;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    sampling_ = false;
    record = record_;
  }
  record.sim_time_s = ros::Time::now().toSec() - start_s;
  record.wall_time_s = (ros::WallTime::now() - wall_start).toSec();
  if (result) {
    record.status.nodes = result->nodes;
    record.status.edges = result->edges;
    record.status.dead_ends = result->dead_ends;
    record.status.loop_closures = result->loop_closures;
    record.status.homing_trials = result->homing_trials;
    record.status.homing_successes = result->homing_successes;
    record.status.relocalizations = result->relocalizations;
    record.status.anchor_loops = result->anchor_loops;
    record.status.lost_nodes = result->lost_nodes;
    record.status.extendable_left = result->extendable_left;
    record.status.implausible_recalibrations = result->implausible_recalibrations;
    record.status.refused_calls = result->refused_calls;
    // The explorer reads a cancel as `paused`; cancelled by the safety net, the run ended as the
    // in-process runner's does at its limit.
    record.status.end_reason = safety_net ? "sim_time_limit" : result->end_reason;
  } else if (safety_net) {
    record.status.end_reason = "sim_time_limit";
  } else {
    record.status.end_reason = "no_result";
  }
  record.status.finished = true;
  if (!finalGraph(&record.graph)) return false;
  // Nodes the client saw appear; a graph loaded from elsewhere may hold more than it saw.
  if (record.node_truth.size() != static_cast<std::size_t>(record.graph.nodeCount())) {
    ROS_WARN("exploration_client: true poses of %zu nodes for a graph of %d; the evaluation uses the first %d",
             record.node_truth.size(), record.graph.nodeCount(), record.graph.nodeCount());
    record.node_truth.resize(static_cast<std::size_t>(record.graph.nodeCount()), record.node_truth.empty()
                                                                                     ? Pose2{}
                                                                                     : record.node_truth.back());
  }
  try {
    const ExplorationSummary summary = summarizeExploration(record, robot_radius_m_);
    writeExplorationResults(record, summary, options_.output_dir);
    ROS_INFO("exploration_client: %s after %.0f s sim / %.0f s wall: %d nodes, %d edges, %d loop closures, "
             "coverage %.2f, node RMSE %.1f cm; results in %s",
             summary.end_reason.c_str(), record.sim_time_s, record.wall_time_s, summary.nodes, summary.edges,
             summary.loop_closures, summary.coverage, summary.node_rmse_rigid_cm, options_.output_dir.c_str());
  } catch (const std::exception& e) {
    ROS_ERROR("exploration_client: cannot write the result folder: %s", e.what());
    return false;
  }
  return true;
}

}  // namespace vgn
