// The exploration planner's MapperClient over graph_mapper's services (add_node, add_relation,
// mark_edge, get_graph, localize, recalibrate, optimize; names configurable). A service that does not answer
// (not up yet, restarting) throws MapperUnavailable; an answer with success = false throws
// InvalidArgument with the mapper's message. graph() and mapFromOdom() come from one get_graph call,
// fetched again only after a mutating call (or invalidate()) since the last fetch.
// Not thread-safe: one caller (the explorer's worker thread).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <ros/ros.h>

#include "view_graph_nav/exploration/mapper_client.h"
#include "view_graph_nav/ros/conversions.h"

namespace vgn {

struct MapperServiceNames {
  std::string add_node = "add_node";
  std::string add_relation = "add_relation";
  std::string mark_edge = "mark_edge";
  std::string get_graph = "get_graph";
  std::string localize = "localize";
  std::string recalibrate = "recalibrate";
  std::string optimize = "optimize";
};

class RosMapperClient : public MapperClient {
 public:
  // `wait_s`: how long (wall time) a call waits for a service that is not advertised yet.
  RosMapperClient(const MapperServiceNames& names, double wait_s);

  NodeId addNode(const Snapshot& snapshot, const Pose2& odometry_pose,
                 const Eigen::Matrix3d& odometry_covariance) override;
  void addPoseRelation(const PoseRelation& relation) override;
  void addTriplet(const TripletMeasurement& triplet) override;
  void addHeading(const HeadingMeasurement& heading) override;
  void markEdge(NodeId a, NodeId b, EdgeKind kind) override;
  void addDeadEnd(NodeId node, double bearing_map_rad) override;
  void recalibrate(NodeId node, const Pose2& odometry_pose, double heading_offset_rad) override;
  std::vector<LocalizeCandidate> localize(const Snapshot& snapshot, const Pose2& map_pose,
                                          const Eigen::Matrix3d& covariance, double mahalanobis2,
                                          double radius_m) override;
  void optimize(const std::string& method) override;
  const ViewGraph& graph() override;
  Pose2 mapFromOdom() override;
  int measurementsOn(NodeId a, NodeId b) override;

  // The graph may have changed behind the client's back (load_graph): fetch it on the next use.
  void invalidate() { stale_ = true; }
  // True when every service answers within the wait (for start-up checks).
  bool servicesUp() const;
  const MapperServiceNames& names() const { return names_; }

 private:
  // Calls `name`; MapperUnavailable / InvalidArgument as above.
  template <typename Service>
  void call(const std::string& name, Service& srv);
  void refresh();

  MapperServiceNames names_;
  double wait_s_;
  bool stale_ = true;
  bool fetched_ = false;
  ViewGraph graph_;
  EdgeMeasurementCounts measurements_;
  Pose2 map_from_odom_;
};

}  // namespace vgn
