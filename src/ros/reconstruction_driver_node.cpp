#include "view_graph_nav/ros/reconstruction_driver_node.h"

#include <cmath>

#include <yaml-cpp/yaml.h>

#include "view_graph_nav/AddNode.h"
#include "view_graph_nav/AddRelation.h"
#include "view_graph_nav/GetGraph.h"
#include "view_graph_nav/Optimize.h"
#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/experiments/spiral.h"
#include "view_graph_nav/experiments/trajectory_io.h"
#include "view_graph_nav/ros/conversions.h"

namespace vgn {

namespace {

// Waypoints every `spacing` of path along the spiral from the origin (odom frame).
std::vector<Eigen::Vector2d> spiralWaypoints(const ReconstructionOptions& o) {
  const SpiralPath spiral(o.start_radius_m, o.turn_spacing_m, o.max_radius_m);
  std::vector<Eigen::Vector2d> path{Eigen::Vector2d::Zero()};
  path.insert(path.end(), spiral.points().begin(), spiral.points().end());
  std::vector<Eigen::Vector2d> out;
  double along = 0.0;
  double next = o.node_spacing_m;
  for (std::size_t i = 1; i < path.size(); ++i) {
    along += (path[i] - path[i - 1]).norm();
    if (along >= next) {
      out.push_back(path[i]);
      next += o.node_spacing_m;
    }
  }
  return out;
}

template <typename Service>
bool callService(const std::string& name, Service& srv) {
  if (!ros::service::call(name, srv)) {
    ROS_ERROR("reconstruction_driver: service %s did not answer", name.c_str());
    return false;
  }
  if (!srv.response.success) {
    ROS_ERROR("reconstruction_driver: %s refused: %s", name.c_str(), srv.response.message.c_str());
    return false;
  }
  return true;
}

}  // namespace

ReconstructionDriver::ReconstructionDriver(const ReconstructionDriverOptions& options, ros::NodeHandle nh)
    : options_(options), nh_(nh), move_(nh, "move", true) {
  arena_ = loadArena(options_.arena_file);
  pixels_ = loadRobotDescription(options_.robot_file).camera.pixels;
  odom_sub_ = nh_.subscribe("odom", 50, &ReconstructionDriver::onOdometry, this);
  truth_sub_ = nh_.subscribe("base_pose_ground_truth", 50, &ReconstructionDriver::onGroundTruth, this);
  snapshot_sub_ = nh_.subscribe("snapshot", 5, &ReconstructionDriver::onSnapshot, this);
}

void ReconstructionDriver::onOdometry(const nav_msgs::Odometry& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  odom_ = msg;
}

void ReconstructionDriver::onGroundTruth(const nav_msgs::Odometry& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  truth_ = msg;
}

void ReconstructionDriver::onSnapshot(const view_graph_nav::Snapshot& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  snapshot_ = msg;
}

bool ReconstructionDriver::captureNode(const ros::Time& after, ReconstructionNode* node,
                                       Eigen::Matrix3d* odometry_covariance) {
  const ros::Time deadline = ros::Time::now() + ros::Duration(30.0);
  while (ros::ok() && ros::Time::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (snapshot_ && odom_ && truth_ && snapshot_->header.stamp > after && odom_->header.stamp > after) {
        node->t_s = snapshot_->header.stamp.toSec();
        node->snapshot = fromSnapshotMsg(*snapshot_);
        fromPoseMsg(odom_->pose.pose, &node->odometry_pose);
        fromPoseMsg(truth_->pose.pose, &node->true_pose);
        *odometry_covariance = fromCovariance6(odom_->pose.covariance);
        return true;
      }
    }
    ros::WallDuration(0.01).sleep();
  }
  ROS_ERROR("reconstruction_driver: no snapshot, odometry and ground truth after %.2f s", after.toSec());
  return false;
}

bool ReconstructionDriver::addNodeToMapper(const ReconstructionNode& node, const Eigen::Matrix3d& covariance) {
  view_graph_nav::AddNode srv;
  srv.request.snapshot = toSnapshotMsg(node.snapshot);
  srv.request.odometry_pose.x = node.odometry_pose.x;
  srv.request.odometry_pose.y = node.odometry_pose.y;
  srv.request.odometry_pose.theta = node.odometry_pose.theta;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) srv.request.odometry_covariance[static_cast<std::size_t>(3 * r + c)] = covariance(r, c);
  }
  return callService("add_node", srv);
}

bool ReconstructionDriver::addTriplet(const TripletMeasurement& t) {
  view_graph_nav::AddRelation srv;
  srv.request.type = view_graph_nav::AddRelation::Request::TRIPLET;
  srv.request.triplet.i = t.i;
  srv.request.triplet.j = t.j;
  srv.request.triplet.k = t.k;
  srv.request.triplet.x_j = {t.x_j.x(), t.x_j.y()};
  srv.request.triplet.x_k = {t.x_k.x(), t.x_k.y()};
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) srv.request.triplet.covariance[static_cast<std::size_t>(4 * r + c)] = t.covariance(r, c);
  }
  return callService("add_relation", srv);
}

bool ReconstructionDriver::addHeading(const HeadingMeasurement& h) {
  view_graph_nav::AddRelation srv;
  srv.request.type = view_graph_nav::AddRelation::Request::HEADING;
  srv.request.heading.from = h.from;
  srv.request.heading.to = h.to;
  srv.request.heading.delta_rad = h.delta_rad;
  srv.request.heading.variance_rad2 = h.variance_rad2;
  return callService("add_relation", srv);
}

bool ReconstructionDriver::run() {
  if (!move_.waitForServer(ros::Duration(60.0)) || !ros::service::waitForService("add_node", 60000) ||
      !ros::service::waitForService("optimize", 60000)) {
    ROS_ERROR("reconstruction_driver: the move action or graph_mapper's services are not there");
    return false;
  }
  ReconstructionRecord record;
  record.arena = arena_;
  record.options = options_.experiment;
  record.seed = options_.seed;
  Random noise(options_.seed);

  ReconstructionNode node;
  Eigen::Matrix3d odometry_covariance;
  if (!captureNode(ros::Time::now(), &node, &odometry_covariance)) return false;
  record.world_from_odom = compose(node.true_pose, inverse(node.odometry_pose));
  record.nodes.push_back(node);
  if (!addNodeToMapper(node, odometry_covariance)) return false;

  const std::vector<Eigen::Vector2d> waypoints = spiralWaypoints(options_.experiment);
  ROS_INFO("reconstruction_driver: %zu spiral waypoints, results in %s", waypoints.size(), options_.output_dir.c_str());
  Pose2 previous_true = node.true_pose;
  for (const Eigen::Vector2d& w : waypoints) {
    if (!ros::ok()) return false;
    const Pose2 at = record.nodes.back().odometry_pose;
    const Eigen::Vector2d d = w - at.position();
    view_graph_nav::MoveGoal goal;
    goal.turn_rad = wrapAngle(std::atan2(d.y(), d.x()) - at.theta);
    goal.distance_m = d.norm();
    move_.sendGoal(goal);
    // The action client waits on wall time; bound it by the sim-time budget at the configured rate.
    const ros::Time move_start = ros::Time::now();
    while (ros::ok() && !move_.waitForResult(ros::Duration(0.05))) {
      if ((ros::Time::now() - move_start).toSec() > options_.move_timeout_s) break;
    }
    const auto result = move_.getResult();
    if (move_.getState() != actionlib::SimpleClientGoalState::SUCCEEDED || !result || !result->success) {
      ROS_WARN("reconstruction_driver: move to waypoint %zu ended without success (%s); stopping the spiral there",
               record.nodes.size(), result ? result->message.c_str() : "no result");
      break;
    }
    const ros::Time stopped = ros::Time::now() + ros::Duration(options_.settle_s);
    ros::Duration(options_.settle_s).sleep();
    if (!captureNode(stopped, &node, &odometry_covariance)) {
      ROS_WARN("reconstruction_driver: stopping the spiral at node %zu", record.nodes.size());
      break;
    }
    const NodeId j = static_cast<NodeId>(record.nodes.size());
    record.true_path_m += (node.true_pose.position() - previous_true.position()).norm();
    previous_true = node.true_pose;
    Pose2 change;
    fromPose2DMsg(result->pose_change, &change);
    node.path_m = record.nodes.back().path_m + change.position().norm();
    record.nodes.push_back(node);
    Eigen::Matrix3d change_covariance;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) change_covariance(r, c) = result->pose_change_covariance[static_cast<std::size_t>(3 * r + c)];
    }
    const OdometryLeg leg =
        noisyLeg(j - 1, j, change, change_covariance, options_.experiment.odometry_noise_fraction, noise);
    record.odometry.push_back(leg);
    if (!addNodeToMapper(node, odometry_covariance)) {  // keep the record and the mapper's ids in step
      record.nodes.pop_back();
      record.odometry.pop_back();
      break;
    }
    // A refused measurement is logged (by callService) and left out; the experiment goes on.
    addHeading({leg.from, leg.to, leg.delta.theta, leg.covariance(2, 2)});
    if (record.odometry.size() >= 2) {
      const TripletMeasurement t = tripletFromLegs(record.odometry[record.odometry.size() - 2], leg);
      record.odometry_triplets.push_back(t);
      addTriplet(t);
    }
  }
  record.duration_s = record.nodes.back().t_s - record.nodes.front().t_s;
  if (record.nodes.size() < 3) {
    ROS_ERROR("reconstruction_driver: only %zu nodes recorded", record.nodes.size());
    return false;
  }

  // Vision links from the stored snapshots, then condition d's link measurements through the mapper.
  measureVision(&record, pixels_);
  const CombinedMeasurements d = combinedOptimisedMeasurements(record);
  int refused = 0;
  for (const TripletMeasurement& t : d.link_triplets) refused += addTriplet(t) ? 0 : 1;
  const std::size_t legs = record.odometry.size();
  for (std::size_t h = legs; h < d.headings.size(); ++h) {  // the legs' headings were sent already
    refused += addHeading(d.headings[h]) ? 0 : 1;
  }
  if (refused > 0) ROS_WARN("reconstruction_driver: the mapper refused %d link measurements", refused);
  const std::vector<ReconstructionResult> results = reconstructAll(record);
  writeReconstructionResults(record, results, options_.output_dir);
  for (const ReconstructionResult& r : results) {
    ROS_INFO("reconstruction_driver: %-18s rigid RMSE %5.2f cm, similarity RMSE %5.2f cm, scale %.3f",
             conditionName(r.condition).c_str(), 100.0 * r.rigid.position_rmse_m,
             100.0 * r.similarity.position_rmse_m, r.scale);
  }

  view_graph_nav::Optimize optimize;
  optimize.request.method = "triplet-batch";
  view_graph_nav::GetGraph get;
  if (!callService("optimize", optimize) || !callService("get_graph", get)) {
    ROS_ERROR("reconstruction_driver: no solution from graph_mapper; the in-process results are in %s",
              options_.output_dir.c_str());
    return false;
  }

  // The mapper's own solution of condition d, evaluated like the others.
  std::vector<Pose2> mapper_estimate;
  std::vector<Pose2> truth;
  std::vector<StampedPose> mapper_tum;
  for (std::size_t i = 0; i < record.nodes.size() && i < get.response.graph.nodes.size(); ++i) {
    const auto& p = get.response.graph.nodes[i].pose;
    mapper_estimate.push_back({p.x, p.y, p.theta});
    truth.push_back(record.nodes[i].true_pose);
    mapper_tum.push_back({record.nodes[i].t_s, compose(record.world_from_odom, mapper_estimate.back())});
  }
  const PoseErrors rigid = poseErrors(mapper_estimate, truth, false);
  const PoseErrors similar = poseErrors(mapper_estimate, truth, true);
  writeTum(options_.output_dir + "/nodes_mapper.tum", mapper_tum);
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "source" << YAML::Value << "graph_mapper (condition d through the nodes)";
  out << YAML::Key << "nodes" << YAML::Value << mapper_estimate.size();
  out << YAML::Key << "rmse_rigid_cm" << YAML::Value << 100.0 * rigid.position_rmse_m;
  out << YAML::Key << "rmse_similarity_cm" << YAML::Value << 100.0 * similar.position_rmse_m;
  out << YAML::Key << "scale" << YAML::Value << 1.0 / similar.alignment.scale;
  out << YAML::Key << "heading_rmse_deg" << YAML::Value << radToDeg(rigid.heading_rmse_rad);
  out << YAML::Key << "heading_max_deg" << YAML::Value << radToDeg(rigid.max_heading_error_rad);
  out << YAML::Key << "optimize" << YAML::Value << optimize.response.message << YAML::EndMap;
  writeFileAtomically(options_.output_dir + "/mapper.yaml", std::string(out.c_str()) + "\n");

  ROS_INFO("reconstruction_driver: %-18s rigid RMSE %5.2f cm, similarity RMSE %5.2f cm, scale %.3f", "graph_mapper",
           100.0 * rigid.position_rmse_m, 100.0 * similar.position_rmse_m, 1.0 / similar.alignment.scale);
  ROS_INFO("reconstruction_driver: %zu nodes, %zu links; results in %s", record.nodes.size(), record.links.size(),
           options_.output_dir.c_str());
  return true;
}

}  // namespace vgn
