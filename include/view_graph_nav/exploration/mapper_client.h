// What the exploration planner needs of the mapper, as an interface: the in-process runner implements it
// over a GraphMapper (InProcessMapper below), the explorer node over graph_mapper's services. Both throw
// the same exceptions, so the planner handles a refused call the same way in and out of ROS:
//   - MapperUnavailable: the mapper did not answer (not up yet, restarting); the call had no effect;
//   - InvalidArgument: the mapper refused the call (its message says why); the graph is unchanged.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/graph/graph_mapper.h"
#include "view_graph_nav/graph/view_graph.h"
#include "view_graph_nav/vision/snapshot.h"

namespace vgn {

class MapperUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class MapperClient {
 public:
  virtual ~MapperClient() = default;

  // A node recorded at `odometry_pose` (odom frame); its map pose is map → odom ⊕ odometry_pose, and
  // the robot is recalibrated at it. Returns the new id.
  virtual NodeId addNode(const Snapshot& snapshot, const Pose2& odometry_pose,
                         const Eigen::Matrix3d& odometry_covariance) = 0;
  virtual void addPoseRelation(const PoseRelation& relation) = 0;
  virtual void addTriplet(const TripletMeasurement& triplet) = 0;
  virtual void addHeading(const HeadingMeasurement& heading) = 0;
  virtual void markEdge(NodeId a, NodeId b, EdgeKind kind) = 0;
  virtual void addDeadEnd(NodeId node, double bearing_map_rad) = 0;
  // The robot stands at `node` (a homing trial to it succeeded) with odometry pose `odometry_pose` and
  // heading offset υ = `heading_offset_rad` against the node's snapshot (eq. 15): recalibrate there.
  virtual void recalibrate(NodeId node, const Pose2& odometry_pose, double heading_offset_rad) = 0;
  // GraphMapper::localize.
  virtual std::vector<LocalizeCandidate> localize(const Snapshot& snapshot, const Pose2& map_pose,
                                                  const Eigen::Matrix3d& covariance, double mahalanobis2,
                                                  double radius_m) = 0;
  // Batch optimisation of the whole graph ("triplet-batch" or "se2"); throws InvalidArgument when the
  // solver fails.
  virtual void optimize(const std::string& method) = 0;
  // The current graph and map → odom (refreshed from the mapper when they may have changed).
  virtual const ViewGraph& graph() = 0;
  virtual Pose2 mapFromOdom() = 0;
  // Measurements recorded along the edge {a, b} (GraphMapper::measurementsOn).
  virtual int measurementsOn(NodeId a, NodeId b) = 0;
};

// The in-process mapper: forwards to a GraphMapper it does not own.
class InProcessMapper : public MapperClient {
 public:
  explicit InProcessMapper(GraphMapper* mapper) : mapper_(mapper) {}

  NodeId addNode(const Snapshot& snapshot, const Pose2& odometry_pose,
                 const Eigen::Matrix3d& odometry_covariance) override {
    return mapper_->addNode(snapshot, odometry_pose, odometry_covariance);
  }
  void addPoseRelation(const PoseRelation& relation) override { mapper_->addPoseRelation(relation); }
  void addTriplet(const TripletMeasurement& triplet) override { mapper_->addTriplet(triplet); }
  void addHeading(const HeadingMeasurement& heading) override { mapper_->addHeading(heading); }
  void markEdge(NodeId a, NodeId b, EdgeKind kind) override { mapper_->markEdge(a, b, kind); }
  void addDeadEnd(NodeId node, double bearing_map_rad) override { mapper_->addDeadEnd(node, bearing_map_rad); }
  void recalibrate(NodeId node, const Pose2& odometry_pose, double heading_offset_rad) override {
    mapper_->recalibrate(node, odometry_pose, heading_offset_rad);
  }
  std::vector<LocalizeCandidate> localize(const Snapshot& snapshot, const Pose2& map_pose,
                                          const Eigen::Matrix3d& covariance, double mahalanobis2,
                                          double radius_m) override {
    return mapper_->localize(snapshot, map_pose, covariance, mahalanobis2, radius_m);
  }
  void optimize(const std::string& method) override { mapper_->optimize(method); }
  const ViewGraph& graph() override { return mapper_->graph(); }
  Pose2 mapFromOdom() override { return mapper_->mapFromOdom(); }
  int measurementsOn(NodeId a, NodeId b) override { return mapper_->measurementsOn(a, b); }

 private:
  GraphMapper* mapper_;
};

}  // namespace vgn
