// The mapper's state and operations, ROS-free: a view graph, its metric embedding kept up to date by
// local relaxation (eq. 19) after every measurement, batch optimisation on request, place recognition
// within a region (d_corr, eq. 4), files, and the recalibration of the path integrator: the map → odom
// correction from the node the robot was last recalibrated at (REP-105: map → odom = P_n ⊕ O_n⁻¹, with
// P_n the node's map pose and O_n the odometry pose recorded there).
// Every operation validates its input first and throws InvalidArgument (or ConfigError for files)
// leaving the state exactly as it was.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/relaxation.h"
#include "view_graph_nav/graph/view_graph.h"

namespace vgn {

struct GraphMapperOptions {
  RelaxationOptions relaxation;
  EmbeddingOptions batch;
  int snapshot_pixels = 0;  // the camera's pixel count; addNode refuses other lengths (0: any, one per graph)
};

struct LocalizeCandidate {
  NodeId node = -1;
  double similarity = 0.0;  // d_corr in [-1, 1]
};

class GraphMapper {
 public:
  explicit GraphMapper(const GraphMapperOptions& options = {});

  // Adds a node recorded at `odometry_pose` (odom frame); its initial map pose is map → odom ⊕ the
  // odometry pose. The new node becomes the recalibration reference. Refuses an empty snapshot, one of
  // another length than options.snapshot_pixels, pixels outside [0, 255], a constant image, and the
  // poses and covariances outside core/physical_limits.h.
  NodeId addNode(const Snapshot& snapshot, const Pose2& odometry_pose, const Eigen::Matrix3d& odometry_covariance);
  // Measurements; each triggers the local relaxation from the nodes it involves.
  RelaxationReport addPoseRelation(const PoseRelation& relation);
  RelaxationReport addTriplet(const TripletMeasurement& triplet);
  RelaxationReport addHeading(const HeadingMeasurement& heading);
  void markEdge(NodeId a, NodeId b, EdgeKind kind);
  void addDeadEnd(NodeId node, double bearing_rad);

  // Nodes whose position lies within Mahalanobis distance² `mahalanobis2` of `pose` under the position
  // part of `covariance`, or within `radius_m` of it, ranked by d_corr of their snapshot to `snapshot`
  // (best first). Nodes without a snapshot are skipped.
  std::vector<LocalizeCandidate> localize(const Snapshot& snapshot, const Pose2& pose, const Eigen::Matrix3d& covariance,
                                          double mahalanobis2, double radius_m) const;

  // "triplet-batch" (default) or "se2". Throws InvalidArgument for another method, SolveFailed (graph
  // unchanged) when the solve is not usable or its cost is not finite (graph/solve_outcome.h).
  SolveReport optimize(const std::string& method);

  void save(const std::string& path) const;
  // Replaces the graph with the file's; on a refused file (ConfigError) or an unreadable one (IoError) the
  // current graph stays.
  void load(const std::string& path);
  // Replaces the graph (as load does, from memory); the last node becomes the reference.
  void setGraph(ViewGraph graph);

  // Recalibrates at node `node` as recorded: the robot stood at the node's odometry pose with the
  // node's recording heading.
  void setReference(NodeId node);
  // The robot stands at node `node` now (a homing trial to it succeeded) with odometry pose
  // `odometry_pose` and heading offset υ (eq. 15) against the node's snapshot: its map pose is the
  // node's position with heading φ_node + υ, so map → odom = (x_n, y_n, φ_n + υ) ⊕ odometry_pose⁻¹ from
  // now on (and follows the node when the graph moves it). Throws InvalidArgument on an unknown id or
  // a non-finite value.
  void recalibrate(NodeId node, const Pose2& odometry_pose, double heading_offset_rad);
  NodeId reference() const { return reference_; }
  // How often map → odom has been re-anchored at a node: a node recorded, a recalibration, a graph
  // loaded or set (the exploration run marks the instants to measure the drift between them).
  long anchorings() const { return anchorings_; }
  // map → odom from the reference node (identity before the first node).
  Pose2 mapFromOdom() const;

  const ViewGraph& graph() const { return graph_; }
  // Number of measurements recorded along the edge {a, b} (pose relations and headings on it, triplets
  // whose consecutive nodes use it).
  int measurementsOn(NodeId a, NodeId b) const;

 private:
  // new_edges: the edges the measurement added (RelaxationOptions::loop_closure_hops checks them).
  RelaxationReport relaxFrom(const std::vector<NodeId>& nodes, const std::vector<std::pair<NodeId, NodeId>>& new_edges);
  // The pairs that have no edge yet (distinct, known nodes; each once).
  std::vector<std::pair<NodeId, NodeId>> missingEdges(const std::vector<std::pair<NodeId, NodeId>>& pairs) const;

  GraphMapperOptions options_;
  ViewGraph graph_;
  NodeId reference_ = -1;
  Pose2 reference_odometry_;          // the odometry pose at the reference node
  double reference_offset_rad_ = 0.0; // υ there
  Pose2 map_from_odom_before_nodes_;
  long anchorings_ = 0;
};

}  // namespace vgn
