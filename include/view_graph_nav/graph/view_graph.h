// The view graph G = (V, E) of the paper's §3: nodes labelled with a snapshot and a pose estimate
// (x, y, φ); edges labelled traversable or non-traversable; dead-end edges (a node plus the bearing at
// which the robot hit an obstacle); and the measurements the embedding is computed from:
//   - pose relations ΔP_ij measured along edges (several per edge, index m), for the SE(2) baseline (eq. 9);
//   - triplet measurements (i, j, k): the positions of j and k in the frame of node i with their joint
//     covariance, cross-covariance included (eqs 10–14); k == i is a go-and-return triplet {i, j, i};
//   - heading measurements Δω_ij: the change of recording heading from i to j, with its variance (eqs 16–18).
// Every mutator validates its input first and throws InvalidArgument with the reason, leaving the graph
// exactly as it was.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/vision/snapshot.h"

namespace vgn {

using NodeId = int;

struct ViewNode {
  NodeId id = -1;
  Snapshot snapshot;                   // may be empty (pose graphs imported from g2o/TORO)
  Pose2 pose;                          // the current estimate in the map frame
  Pose2 odometry_pose;                 // the odometry estimate when the node was recorded (odom frame)
  Eigen::Matrix3d odometry_covariance = Eigen::Matrix3d::Zero();
  std::vector<double> dead_end_bearings_rad;  // map-frame bearings of obstacle hits from this node
};

enum class EdgeKind { kTraversable, kNonTraversable };

struct ViewEdge {
  NodeId a = -1;  // a < b (edges are undirected)
  NodeId b = -1;
  EdgeKind kind = EdgeKind::kTraversable;
};

// ΔP_ij: the pose of node `to` in the frame of node `from` (eq. 9), with its covariance.
struct PoseRelation {
  NodeId from = -1;
  NodeId to = -1;
  Pose2 delta;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
};

// Triplet (i, j, k) (eq. 10): positions of j and k in the frame of i (x_i = 0), joint covariance of
// (x_j, y_j, x_k, y_k). k == i is a go-and-return triplet.
struct TripletMeasurement {
  NodeId i = -1;
  NodeId j = -1;
  NodeId k = -1;
  Eigen::Vector2d x_j = Eigen::Vector2d::Zero();
  Eigen::Vector2d x_k = Eigen::Vector2d::Zero();
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Identity();
};

// Δω_ij = φ_r,j − φ_r,i (eq. 16 with the sign of the notes §5), with its variance.
struct HeadingMeasurement {
  NodeId from = -1;
  NodeId to = -1;
  double delta_rad = 0.0;
  double variance_rad2 = 1e-4;
};

class ViewGraph {
 public:
  // Adds a node and returns its id (0, 1, 2, … in order). Throws on a non-finite pose or a covariance
  // that is not symmetric positive semi-definite, a non-finite snapshot pixel, or a non-empty snapshot
  // whose length differs from that of the graph's other non-empty snapshots.
  // Stored angles (poses, deltas, bearings) are wrapped to (-π, π] (wrapping is exact on that range).
  NodeId addNode(const Snapshot& snapshot, const Pose2& pose, const Pose2& odometry_pose = {},
                 const Eigen::Matrix3d& odometry_covariance = Eigen::Matrix3d::Zero());
  // Adds or relabels the edge {a, b}. Throws on an unknown id or a = b.
  void setEdge(NodeId a, NodeId b, EdgeKind kind);
  void addDeadEnd(NodeId node, double bearing_rad);
  // Measurements: the nodes must exist, be distinct (except k == i for triplets), the values finite and
  // the covariances symmetric positive-definite. A pose relation or triplet adds a traversable edge
  // between consecutive nodes if there is none (a non-traversable edge is not relabelled).
  void addPoseRelation(const PoseRelation& relation);
  void addTriplet(const TripletMeasurement& triplet);
  void addHeading(const HeadingMeasurement& heading);
  // Overwrites node poses (estimates); throws on an unknown id or a non-finite pose.
  void setPose(NodeId node, const Pose2& pose);

  int nodeCount() const { return static_cast<int>(nodes_.size()); }
  bool hasNode(NodeId id) const { return id >= 0 && id < nodeCount(); }
  const ViewNode& node(NodeId id) const;
  const std::vector<ViewNode>& nodes() const { return nodes_; }
  const std::vector<ViewEdge>& edges() const { return edges_; }
  const ViewEdge* findEdge(NodeId a, NodeId b) const;
  // Nodes sharing an edge with `id` (any kind), sorted.
  std::vector<NodeId> neighbours(NodeId id) const;
  // Nodes sharing a traversable edge with `id`, sorted.
  std::vector<NodeId> traversableNeighbours(NodeId id) const;
  const std::vector<PoseRelation>& poseRelations() const { return pose_relations_; }
  const std::vector<TripletMeasurement>& triplets() const { return triplets_; }
  const std::vector<HeadingMeasurement>& headings() const { return headings_; }
  // Indices into triplets() of the triplets that involve `id` (as i, j or k).
  const std::vector<int>& tripletsOf(NodeId id) const;
  // Indices into poseRelations() of the pose relations that involve `id`.
  const std::vector<int>& poseRelationsOf(NodeId id) const;
  // Indices into headings() of the heading measurements that involve `id`.
  const std::vector<int>& headingsOf(NodeId id) const;

  bool operator==(const ViewGraph& other) const;

 private:
  void requireNode(NodeId id, const char* what) const;
  void addEdgeIfMissing(NodeId a, NodeId b);

  std::vector<ViewNode> nodes_;
  std::vector<ViewEdge> edges_;
  std::map<std::pair<NodeId, NodeId>, int> edge_index_;
  std::vector<std::vector<NodeId>> adjacency_;
  std::vector<PoseRelation> pose_relations_;
  std::vector<TripletMeasurement> triplets_;
  std::vector<HeadingMeasurement> headings_;
  std::vector<std::vector<int>> triplets_of_;
  std::vector<std::vector<int>> headings_of_;
  std::vector<std::vector<int>> relations_of_;
};

// Checks that a covariance is finite, symmetric (relative tolerance 1e-9) and positive-definite;
// returns false with the reason in *why otherwise.
bool isSymmetricPositiveDefinite(const Eigen::MatrixXd& covariance, std::string* why);

}  // namespace vgn
