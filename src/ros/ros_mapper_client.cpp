#include "view_graph_nav/ros/ros_mapper_client.h"

#include <algorithm>

#include "view_graph_nav/AddNode.h"
#include "view_graph_nav/AddRelation.h"
#include "view_graph_nav/GetGraph.h"
#include "view_graph_nav/Localize.h"
#include "view_graph_nav/MarkEdge.h"
#include "view_graph_nav/Optimize.h"
#include "view_graph_nav/Recalibrate.h"
#include "view_graph_nav/core/errors.h"

namespace vgn {

RosMapperClient::RosMapperClient(const MapperServiceNames& names, double wait_s) : names_(names), wait_s_(wait_s) {}

template <typename Service>
void RosMapperClient::call(const std::string& name, Service& srv) {
  // A call to a service that is not advertised fails at once; wait briefly for it once and retry.
  if (!ros::service::call(name, srv)) {
    if (!ros::service::waitForService(name, ros::Duration(wait_s_)) || !ros::service::call(name, srv)) {
      throw MapperUnavailable("service " + name + " did not answer");
    }
  }
  if (!srv.response.success) throw InvalidArgument(name + " refused: " + srv.response.message);
}

NodeId RosMapperClient::addNode(const Snapshot& snapshot, const Pose2& odometry_pose,
                                const Eigen::Matrix3d& odometry_covariance) {
  view_graph_nav::AddNode srv;
  srv.request.snapshot = toSnapshotMsg(snapshot);
  srv.request.odometry_pose = toPose2DMsg(odometry_pose);
  srv.request.odometry_covariance = toArray9(odometry_covariance);
  stale_ = true;
  call(names_.add_node, srv);
  return srv.response.id;
}

void RosMapperClient::addPoseRelation(const PoseRelation& relation) {
  view_graph_nav::AddRelation srv;
  srv.request.type = view_graph_nav::AddRelation::Request::POSE_RELATION;
  auto& m = srv.request.pose_relation;
  m.from = relation.from;
  m.to = relation.to;
  m.delta = toPose2DMsg(relation.delta);
  m.covariance = toArray9(relation.covariance);
  stale_ = true;
  call(names_.add_relation, srv);
}

void RosMapperClient::addTriplet(const TripletMeasurement& triplet) {
  view_graph_nav::AddRelation srv;
  srv.request.type = view_graph_nav::AddRelation::Request::TRIPLET;
  auto& m = srv.request.triplet;
  m.i = triplet.i;
  m.j = triplet.j;
  m.k = triplet.k;
  m.x_j = {triplet.x_j.x(), triplet.x_j.y()};
  m.x_k = {triplet.x_k.x(), triplet.x_k.y()};
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m.covariance[static_cast<std::size_t>(4 * r + c)] = triplet.covariance(r, c);
  }
  stale_ = true;
  call(names_.add_relation, srv);
}

void RosMapperClient::addHeading(const HeadingMeasurement& heading) {
  view_graph_nav::AddRelation srv;
  srv.request.type = view_graph_nav::AddRelation::Request::HEADING;
  srv.request.heading.from = heading.from;
  srv.request.heading.to = heading.to;
  srv.request.heading.delta_rad = heading.delta_rad;
  srv.request.heading.variance_rad2 = heading.variance_rad2;
  stale_ = true;
  call(names_.add_relation, srv);
}

void RosMapperClient::markEdge(NodeId a, NodeId b, EdgeKind kind) {
  view_graph_nav::MarkEdge srv;
  srv.request.a = a;
  srv.request.b = b;
  srv.request.kind = kind == EdgeKind::kTraversable ? view_graph_nav::MarkEdge::Request::TRAVERSABLE
                                                    : view_graph_nav::MarkEdge::Request::NON_TRAVERSABLE;
  stale_ = true;
  call(names_.mark_edge, srv);
}

void RosMapperClient::addDeadEnd(NodeId node, double bearing_map_rad) {
  view_graph_nav::MarkEdge srv;
  srv.request.a = node;
  srv.request.b = -1;
  srv.request.kind = view_graph_nav::MarkEdge::Request::DEAD_END;
  srv.request.bearing_rad = bearing_map_rad;
  stale_ = true;
  call(names_.mark_edge, srv);
}

void RosMapperClient::recalibrate(NodeId node, const Pose2& odometry_pose, double heading_offset_rad) {
  view_graph_nav::Recalibrate srv;
  srv.request.node_id = node;
  srv.request.odometry_pose = toPose2DMsg(odometry_pose);
  srv.request.heading_offset_rad = heading_offset_rad;
  stale_ = true;
  call(names_.recalibrate, srv);
}

void RosMapperClient::optimize(const std::string& method) {
  view_graph_nav::Optimize srv;
  srv.request.method = method;
  stale_ = true;
  call(names_.optimize, srv);
}

std::vector<LocalizeCandidate> RosMapperClient::localize(const Snapshot& snapshot, const Pose2& map_pose,
                                                         const Eigen::Matrix3d& covariance, double mahalanobis2,
                                                         double radius_m) {
  view_graph_nav::Localize srv;
  srv.request.snapshot = toSnapshotMsg(snapshot);
  srv.request.pose = toPose2DMsg(map_pose);
  srv.request.covariance = toArray9(covariance);
  srv.request.mahalanobis2 = mahalanobis2;
  srv.request.radius_m = radius_m;
  call(names_.localize, srv);
  const auto& ids = srv.response.node_ids;
  const auto& similarities = srv.response.similarities;
  if (ids.size() != similarities.size()) {
    throw InvalidArgument(names_.localize + " answered " + std::to_string(ids.size()) + " ids but " +
                          std::to_string(similarities.size()) + " similarities");
  }
  std::vector<LocalizeCandidate> out;
  for (std::size_t i = 0; i < ids.size(); ++i) out.push_back({ids[i], similarities[i]});
  return out;
}

void RosMapperClient::refresh() {
  if (!stale_ && fetched_) return;
  view_graph_nav::GetGraph srv;
  call(names_.get_graph, srv);
  Pose2 map_from_odom;
  if (!fromPose2DMsg(srv.response.map_from_odom, &map_from_odom)) {
    throw InvalidArgument(names_.get_graph + " answered a non-finite map_from_odom");
  }
  EdgeMeasurementCounts measurements;
  ViewGraph graph = fromViewGraphMsg(srv.response.graph, &measurements);
  graph_ = std::move(graph);
  measurements_ = std::move(measurements);
  map_from_odom_ = map_from_odom;
  stale_ = false;
  fetched_ = true;
}

const ViewGraph& RosMapperClient::graph() {
  refresh();
  return graph_;
}

Pose2 RosMapperClient::mapFromOdom() {
  refresh();
  return map_from_odom_;
}

int RosMapperClient::measurementsOn(NodeId a, NodeId b) {
  refresh();
  const auto it = measurements_.find({std::min(a, b), std::max(a, b)});
  return it == measurements_.end() ? 0 : it->second;
}

bool RosMapperClient::servicesUp() const {
  const ros::Duration wait(wait_s_);
  for (const std::string* name : {&names_.add_node, &names_.add_relation, &names_.mark_edge, &names_.get_graph,
                                  &names_.localize, &names_.recalibrate, &names_.optimize}) {
    if (!ros::service::waitForService(*name, wait)) return false;
  }
  return true;
}

}  // namespace vgn
