#include "view_graph_nav/graph/graph_mapper.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/LU>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/physical_limits.h"
#include "view_graph_nav/graph/solve_outcome.h"
#include "view_graph_nav/graph/view_graph_io.h"
#include "view_graph_nav/vision/snapshot_ops.h"

namespace vgn {

GraphMapper::GraphMapper(const GraphMapperOptions& options) : options_(options) {}

Pose2 GraphMapper::mapFromOdom() const {
  if (reference_ < 0 || !graph_.hasNode(reference_)) return map_from_odom_before_nodes_;
  const ViewNode& n = graph_.node(reference_);
  const Pose2 robot_in_map{n.pose.x, n.pose.y, wrapAngle(n.pose.theta + reference_offset_rad_)};
  return compose(robot_in_map, inverse(reference_odometry_));
}

NodeId GraphMapper::addNode(const Snapshot& snapshot, const Pose2& odometry_pose,
                            const Eigen::Matrix3d& odometry_covariance) {
  // A mapped place needs its view: place recognition and homing use it (imported pose graphs without
  // snapshots come in through load, not here).
  if (snapshot.values.empty()) throw InvalidArgument("snapshot is empty");
  if (options_.snapshot_pixels > 0 && snapshot.size() != options_.snapshot_pixels) {
    throw InvalidArgument("snapshot has " + std::to_string(snapshot.size()) + " pixels, the configured count is " +
                          std::to_string(options_.snapshot_pixels));
  }
  requireValidSnapshot(snapshot, "snapshot");
  normalized(snapshot);  // throws for a zero-variance image, which place recognition cannot use
  if (!graph_.nodes().empty() && !graph_.nodes().front().snapshot.values.empty() &&
      graph_.nodes().front().snapshot.size() != snapshot.size()) {
    throw InvalidArgument("snapshot has " + std::to_string(snapshot.size()) + " pixels, the graph's have " +
                          std::to_string(graph_.nodes().front().snapshot.size()));
  }
  const std::string pose_why = poseProblem(odometry_pose);
  if (!pose_why.empty()) throw InvalidArgument("odometry pose: " + pose_why);
  const Pose2 initial = compose(mapFromOdom(), odometry_pose);
  const NodeId id = graph_.addNode(snapshot, initial, odometry_pose, odometry_covariance);
  setReference(id);
  return id;
}

RelaxationReport GraphMapper::relaxFrom(const std::vector<NodeId>& nodes,
                                        const std::vector<std::pair<NodeId, NodeId>>& new_edges) {
  RelaxationReport total;
  std::set<NodeId> done;
  for (NodeId v : nodes) {
    if (!done.insert(v).second) continue;
    // The loop-closure check once, with the first node.
    const RelaxationReport r = relaxLocally(&graph_, v, options_.relaxation,
                                            done.size() == 1 ? new_edges : std::vector<std::pair<NodeId, NodeId>>{});
    total.escalations += r.escalations;
    total.node_updates += r.node_updates;
    total.total_move_m += r.total_move_m;
    total.time_s += r.time_s;
    total.capped = total.capped || r.capped;
  }
  return total;
}

std::vector<std::pair<NodeId, NodeId>> GraphMapper::missingEdges(
    const std::vector<std::pair<NodeId, NodeId>>& pairs) const {
  std::vector<std::pair<NodeId, NodeId>> missing;
  for (const auto& [a, b] : pairs) {
    const bool listed = std::find_if(missing.begin(), missing.end(), [a = a, b = b](const auto& e) {
                          return (e.first == a && e.second == b) || (e.first == b && e.second == a);
                        }) != missing.end();
    if (a != b && !listed && graph_.hasNode(a) && graph_.hasNode(b) && graph_.findEdge(a, b) == nullptr) {
      missing.emplace_back(a, b);
    }
  }
  return missing;
}

RelaxationReport GraphMapper::addPoseRelation(const PoseRelation& relation) {
  const auto new_edges = missingEdges({{relation.from, relation.to}});
  graph_.addPoseRelation(relation);
  return relaxFrom({relation.to, relation.from}, new_edges);
}

RelaxationReport GraphMapper::addTriplet(const TripletMeasurement& triplet) {
  const auto new_edges = missingEdges({{triplet.i, triplet.j}, {triplet.j, triplet.k}});
  graph_.addTriplet(triplet);
  return relaxFrom({triplet.k, triplet.j, triplet.i}, new_edges);
}

RelaxationReport GraphMapper::addHeading(const HeadingMeasurement& heading) {
  graph_.addHeading(heading);
  return relaxFrom({heading.to, heading.from}, {});  // a heading adds no edge
}

void GraphMapper::markEdge(NodeId a, NodeId b, EdgeKind kind) { graph_.setEdge(a, b, kind); }

void GraphMapper::addDeadEnd(NodeId node, double bearing_rad) { graph_.addDeadEnd(node, bearing_rad); }

std::vector<LocalizeCandidate> GraphMapper::localize(const Snapshot& snapshot, const Pose2& pose,
                                                     const Eigen::Matrix3d& covariance, double mahalanobis2,
                                                     double radius_m) const {
  requireValidSnapshot(snapshot, "snapshot");
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta)) {
    throw InvalidArgument("pose has a non-finite value");
  }
  const std::string pose_why = poseProblem(pose);
  if (!pose_why.empty()) throw InvalidArgument("pose: " + pose_why);
  if (!std::isfinite(mahalanobis2) || mahalanobis2 < 0.0 || !std::isfinite(radius_m) || radius_m < 0.0) {
    throw InvalidArgument("mahalanobis2 and radius_m must be finite and >= 0");
  }
  const Eigen::Matrix2d position_covariance = covariance.topLeftCorner<2, 2>();
  const bool use_mahalanobis = mahalanobis2 > 0.0;
  Eigen::Matrix2d information = Eigen::Matrix2d::Zero();
  if (use_mahalanobis) {
    // The whole matrix is checked (a NaN or an asymmetry in the heading row is a corrupt request, even if
    // only the position part is used); the position part must be invertible.
    const std::string full_why = semiDefiniteCovarianceProblem(covariance);
    if (!full_why.empty()) throw InvalidArgument("covariance: " + full_why);
    std::string why;
    if (!isSymmetricPositiveDefinite(position_covariance, &why)) {
      throw InvalidArgument("covariance (position part): " + why);
    }
    information = position_covariance.inverse();
  }
  std::vector<LocalizeCandidate> out;
  for (const ViewNode& n : graph_.nodes()) {
    if (n.snapshot.values.empty()) continue;
    if (n.snapshot.size() != snapshot.size()) {
      throw InvalidArgument("snapshot has " + std::to_string(snapshot.size()) + " pixels, the graph's have " +
                            std::to_string(n.snapshot.size()));
    }
    const Eigen::Vector2d d = n.pose.position() - pose.position();
    const bool inside = d.norm() <= radius_m || (use_mahalanobis && d.dot(information * d) <= mahalanobis2);
    if (!inside) continue;
    out.push_back({n.id, dCorr(snapshot, n.snapshot)});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const LocalizeCandidate& a, const LocalizeCandidate& b) { return a.similarity > b.similarity; });
  return out;
}

SolveReport GraphMapper::optimize(const std::string& method) {
  const bool triplet = method.empty() || method == "triplet-batch";
  if (!triplet && method != "se2") {
    throw InvalidArgument("unknown optimisation method '" + escapedForMessage(method, 40) +
                          "' (expected triplet-batch or se2)");
  }
  // Solved on a copy: a failed solve (one of the two triplet-batch problems may fail alone) leaves the
  // graph exactly as it was.
  ViewGraph solved = graph_;
  const SolveReport report =
      triplet ? solveTripletBatch(&solved, options_.batch) : solveSe2Batch(&solved, options_.batch);
  requireSolveUsable(report, "optimize " + (triplet ? std::string("triplet-batch") : method));
  graph_ = std::move(solved);
  return report;
}

void GraphMapper::save(const std::string& path) const { saveViewGraph(graph_, path); }

void GraphMapper::load(const std::string& path) { setGraph(loadViewGraph(path)); }  // throws before anything changes

void GraphMapper::setGraph(ViewGraph graph) {
  graph_ = std::move(graph);
  reference_ = -1;
  if (graph_.nodeCount() > 0) setReference(graph_.nodeCount() - 1);
}

void GraphMapper::setReference(NodeId node) {
  if (!graph_.hasNode(node)) throw InvalidArgument("unknown node id " + std::to_string(node));
  reference_ = node;
  reference_odometry_ = graph_.node(node).odometry_pose;
  reference_offset_rad_ = 0.0;
  ++anchorings_;
}

void GraphMapper::recalibrate(NodeId node, const Pose2& odometry_pose, double heading_offset_rad) {
  if (!graph_.hasNode(node)) throw InvalidArgument("recalibrate: unknown node id " + std::to_string(node));
  if (!std::isfinite(odometry_pose.x) || !std::isfinite(odometry_pose.y) || !std::isfinite(odometry_pose.theta) ||
      !std::isfinite(heading_offset_rad)) {
    throw InvalidArgument("recalibrate: odometry pose and heading offset must be finite");
  }
  std::string why = poseProblem(odometry_pose);
  if (why.empty()) why = angleProblem(heading_offset_rad);
  if (!why.empty()) throw InvalidArgument("recalibrate: " + why);
  reference_ = node;
  reference_odometry_ = odometry_pose;
  reference_offset_rad_ = wrapAngle(heading_offset_rad);
  ++anchorings_;
}

int GraphMapper::measurementsOn(NodeId a, NodeId b) const {
  const NodeId lo = std::min(a, b);
  const NodeId hi = std::max(a, b);
  auto on = [&](NodeId p, NodeId q) { return std::min(p, q) == lo && std::max(p, q) == hi; };
  int count = 0;
  for (const PoseRelation& r : graph_.poseRelations()) count += on(r.from, r.to) ? 1 : 0;
  for (const HeadingMeasurement& h : graph_.headings()) count += on(h.from, h.to) ? 1 : 0;
  for (const TripletMeasurement& t : graph_.triplets()) count += (on(t.i, t.j) || on(t.j, t.k)) ? 1 : 0;
  return count;
}

}  // namespace vgn
