// fuseHeading, the heading network, and the exploration planner's side of both: the fused
// recalibration (ExplorationPlanner::recalibrationOffset) and the anchoring loop that bounds the
// heading uncertainty of the nodes it extends (exploration_planner.cpp is near the 600-line limit).
#include "view_graph_nav/exploration/heading_fusion.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/exploration/exploration_planner.h"
#include "planner_detail.h"

namespace vgn {

FusedHeading fuseHeading(double prior_rad, double prior_variance_rad2, double measured_rad,
                         double measured_variance_rad2) {
  if (!std::isfinite(prior_rad) || !std::isfinite(measured_rad)) {
    throw InvalidArgument("fuseHeading: the headings must be finite, got " + formatNumber(prior_rad) + " and " +
                          formatNumber(measured_rad));
  }
  if (!(prior_variance_rad2 >= 0.0 && std::isfinite(prior_variance_rad2)) ||
      !(measured_variance_rad2 >= 0.0 && std::isfinite(measured_variance_rad2))) {
    throw InvalidArgument("fuseHeading: the variances must be finite and >= 0, got " +
                          formatNumber(prior_variance_rad2) + " and " + formatNumber(measured_variance_rad2));
  }
  FusedHeading f;
  const double total = prior_variance_rad2 + measured_variance_rad2;
  f.gain = total > 0.0 ? prior_variance_rad2 / total : 1.0;
  f.heading_rad = wrapAngle(prior_rad + f.gain * wrapAngle(measured_rad - prior_rad));
  f.variance_rad2 = (1.0 - f.gain) * prior_variance_rad2;
  return f;
}

struct HeadingNetwork::Factor {
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
};

HeadingNetwork::HeadingNetwork() = default;
HeadingNetwork::~HeadingNetwork() = default;
HeadingNetwork::HeadingNetwork(HeadingNetwork&&) noexcept = default;
HeadingNetwork& HeadingNetwork::operator=(HeadingNetwork&&) noexcept = default;

void HeadingNetwork::addFreeNode(NodeId node) {
  if (node < 0) throw InvalidArgument("HeadingNetwork::addFreeNode: node id " + std::to_string(node) + " is negative");
  if (index_.emplace(node, static_cast<int>(index_.size())).second) factor_.reset();
}

void HeadingNetwork::addMeasurement(NodeId a, NodeId b, double variance_rad2) {
  if (a < 0 || b < 0 || a == b) {
    throw InvalidArgument("HeadingNetwork::addMeasurement: nodes " + std::to_string(a) + " and " + std::to_string(b) +
                          " must be two different ids >= 0");
  }
  if (!(variance_rad2 > 0.0 && std::isfinite(variance_rad2))) {
    throw InvalidArgument("HeadingNetwork::addMeasurement: the variance must be finite and > 0, got " +
                          formatNumber(variance_rad2));
  }
  measurements_.push_back({a, b, 1.0 / variance_rad2});
  factor_.reset();
}

void HeadingNetwork::factorise() {
  const int n = static_cast<int>(index_.size());
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(n) + 4 * measurements_.size());
  for (int i = 0; i < n; ++i) entries.emplace_back(i, i, 1.0 / (kPi * kPi));
  for (const Measurement& m : measurements_) {
    const auto a = index_.find(m.a);
    const auto b = index_.find(m.b);
    const bool fa = a != index_.end();
    const bool fb = b != index_.end();
    if (fa) entries.emplace_back(a->second, a->second, m.weight);
    if (fb) entries.emplace_back(b->second, b->second, m.weight);
    if (fa && fb) {
      entries.emplace_back(a->second, b->second, -m.weight);
      entries.emplace_back(b->second, a->second, -m.weight);
    }
  }
  Eigen::SparseMatrix<double> information(n, n);
  information.setFromTriplets(entries.begin(), entries.end());  // duplicates are summed
  factor_ = std::make_unique<Factor>();
  factor_->ldlt.compute(information);
}

double HeadingNetwork::variance(NodeId node) {
  if (node < 0) throw InvalidArgument("HeadingNetwork::variance: node id " + std::to_string(node) + " is negative");
  const auto it = index_.find(node);
  return it == index_.end() ? 0.0 : resistance(it->second, -1);
}

double HeadingNetwork::resistance(int row_a, int row_b) {
  if (!factor_) factorise();
  // Positive definite by the priors, so the factorisation cannot fail short of non-finite weights,
  // which addMeasurement refuses.
  Eigen::VectorXd difference = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(index_.size()));
  if (row_a >= 0) difference(row_a) = 1.0;
  if (row_b >= 0) difference(row_b) = -1.0;
  return difference.dot(factor_->ldlt.solve(difference));
}

double HeadingNetwork::relativeVariance(NodeId a, NodeId b) {
  if (a < 0 || b < 0) {
    throw InvalidArgument("HeadingNetwork::relativeVariance: node ids " + std::to_string(a) + " and " +
                          std::to_string(b) + " must be >= 0");
  }
  if (a == b) return 0.0;
  const auto ia = index_.find(a);
  const auto ib = index_.find(b);
  if (ia == index_.end() && ib == index_.end()) return 0.0;
  return resistance(ia == index_.end() ? -1 : ia->second, ib == index_.end() ? -1 : ib->second);
}

double ExplorationPlanner::robotHeadingVariance() const {
  return anchor_heading_variance_ + relative_.covariance()(2, 2);
}

double ExplorationPlanner::measuredHeadingVariance(NodeId node) const {
  const auto known = node_heading_variance_.find(node);
  // A node the planner did not record (a loaded graph) counts as exact: the paper's reset.
  const double node_variance = known == node_heading_variance_.end() ? 0.0 : known->second;
  return node_variance + options_.heading_offset_variance_rad2;
}

double ExplorationPlanner::recalibrationTurnVariance(NodeId node) {
  if (leg_start_ < 0) return robotHeadingVariance() + measuredHeadingVariance(node) + refused_turn_variance_;
  // The turn is the innovation of the leg's heading measurement leg start → node: the two nodes'
  // headings are correlated through the map (a neighbour is known relative to the leg start far
  // better than either is relative to the start node), so the network's relative variance, the
  // υ measured at the leg start, the drift since and the υ measured now.
  return headings_.relativeVariance(leg_start_, node) + leg_start_offset_variance_ + relative_.covariance()(2, 2) +
         options_.heading_offset_variance_rad2 + refused_turn_variance_;
}

double ExplorationPlanner::recalibrationOffset(NodeId node, double heading_offset_rad) {
  const double measured_variance = measuredHeadingVariance(node);
  if (options_.recalibration != "fused" || leg_start_ == node || leg_start_ < 0) {
    // Reset; also when the robot's heading came from this node (the prior's error is the node's own).
    anchor_heading_variance_ = measured_variance;
    return heading_offset_rad;
  }
  const double node_heading = mapper_->graph().node(node).pose.theta;
  const FusedHeading f = fuseHeading(mapPose().theta, robotHeadingVariance(),
                                     wrapAngle(node_heading + heading_offset_rad), measured_variance);
  anchor_heading_variance_ = f.variance_rad2;
  return wrapAngle(f.heading_rad - node_heading);
}

std::optional<ExplorationRequest> ExplorationPlanner::anchorLoop(NodeId node) {
  const double limit = options_.max_extension_heading_stddev_rad;
  if (limit <= 0.0) return std::nullopt;
  const double own = headings_.variance(node);
  if (own <= limit * limit) return std::nullopt;
  const ViewGraph& g = mapper_->graph();
  const Eigen::Vector2d here = g.node(node).pose.position();
  // The nearest node whose heading is within the bound, else the best known one; either at least
  // halves the standard deviation.
  const double useful = 0.25 * own;
  NodeId nearest = -1, best = -1;
  double nearest_m = options_.loop_distance_m, nearest_variance = 0.0, best_variance = useful;
  for (const ViewNode& w : g.nodes()) {
    const double d = (w.pose.position() - here).norm();
    if (w.id == node || d > options_.loop_distance_m) continue;
    if (anchor_pairs_.count({std::min(node, w.id), std::max(node, w.id)}) != 0 || !untriedTarget(w.id)) continue;
    const ViewEdge* e = g.findEdge(node, w.id);
    if (e != nullptr && e->kind == EdgeKind::kNonTraversable) continue;
    const double v = headings_.variance(w.id);
    if (v < best_variance) {
      best_variance = v;
      best = w.id;
    }
    if (v <= std::min(useful, limit * limit) && d <= nearest_m) {
      nearest_m = d;
      nearest = w.id;
      nearest_variance = v;
    }
  }
  const NodeId target = nearest >= 0 ? nearest : best;
  if (target < 0) return std::nullopt;
  const double target_variance = target == nearest ? nearest_variance : best_variance;
  anchor_pairs_.insert({std::min(node, target), std::max(node, target)});
  ++status_.anchor_loops;
  route_.clear();
  return homeTo(target, ExplorationStep::kCloseLoop,
                "anchor: " + planner_detail::nodeName(node) + " -> " + planner_detail::nodeName(target) +
                    " (heading sd " + formatNumber(std::round(10.0 * radToDeg(std::sqrt(own))) / 10.0) + " deg, " +
                    formatNumber(std::round(10.0 * radToDeg(std::sqrt(target_variance))) / 10.0) +
                    " there)");
}

}  // namespace vgn
