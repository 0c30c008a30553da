// Route following and re-localisation of the exploration planner (§4, Fig. 5): re-localisation after a
// failed trial, the periodic batch optimisation, the focus subgraph, Dijkstra with the number of
// measurements as edge weight, the hops of a route, and the exploration step drawn at a node that
// cannot be extended. Route learning and integration are in exploration_planner.cpp.
#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/exploration/exploration_planner.h"
#include "planner_detail.h"

namespace vgn {

using planner_detail::directionOpen;
using planner_detail::kCovarianceFloor;
using planner_detail::nodeName;

ExplorationRequest ExplorationPlanner::relocalize(const Snapshot& view) {
  if (localize_attempts_ >= options_.max_localize_attempts) {
    // max_lost_nodes: map the place instead of giving up, linked by the path integrator since leg_start_.
    const bool may_record = lost_nodes_in_a_row_ < options_.max_lost_nodes && leg_start_ >= 0 &&
                            mapper_->graph().hasNode(leg_start_) &&
                            view.values.size() == leg_start_view_.values.size();
    if (may_record && proximity() <= options_.max_record_proximity) {
      ++lost_nodes_in_a_row_;
      ++status_.lost_nodes;
      clearance_moves_ = 0;
      localize_attempts_ = 0;
      avoidance_failures_in_a_row_ = 0;
      failed_targets_.clear();
      try {
        recordNode(view);
      } catch (const InvalidArgument& e) {
        noteError(e);
        return finish("lost");
      }
      return decideAtNode();
    }
    // max_clearance_moves: an obstacle within reach keeps the node from being recorded; get away from it.
    if (may_record && clearance_moves_ < options_.max_clearance_moves) {
      if (const std::optional<double> away = turnAwayFromObstacles()) {
        ++clearance_moves_;
        escape_turns_ = 0;
        return issue(escapeMove(options_.escape_distance_m, *away,
                                "clearance " + std::to_string(clearance_moves_) + " (an obstacle within reach, IR " +
                                    formatNumber(std::round(proximity())) + ")"));
      }
    }
    return finish("lost");
  }
  if (localize_attempts_ == 0 && leg_start_ >= 0 && failed_targets_.count(leg_start_) == 0 &&
      mapper_->graph().hasNode(leg_start_)) {
    // First back to the node the robot last stood at: the way there is the one it has just driven.
    ++localize_attempts_;
    ++status_.relocalizations;
    return homeTo(leg_start_, ExplorationStep::kRelocalize, "relocalize: back to " + nodeName(leg_start_));
  }
  const Pose2 pose = mapPose();
  const Eigen::Matrix3d covariance = legCovarianceInMap() + kCovarianceFloor * Eigen::Matrix3d::Identity();
  const double radius = options_.focus_base_radius_m * std::pow(2.0, localize_attempts_);
  ++localize_attempts_;
  ++status_.relocalizations;
  std::vector<LocalizeCandidate> candidates;
  try {
    candidates = mapper_->localize(view, pose, covariance, options_.focus_mahalanobis2, radius);
  } catch (const InvalidArgument& e) {
    noteError(e);
  }
  // Nothing new in the region: the failed targets may be tried again from where the robot is now.
  bool untried = false;
  for (const LocalizeCandidate& c : candidates) untried = untried || failed_targets_.count(c.node) == 0;
  if (!untried) failed_targets_.clear();
  double similarity = 0.0;  // similar enough, not the node a trial just failed to reach
  const NodeId chosen = planner_detail::similarCandidate(mapper_->graph(), candidates, options_.localize_similarity,
                                                         failed_targets_, options_.localize_choice, pose.position(),
                                                         &similarity);
  if (chosen >= 0) {
    return homeTo(chosen, ExplorationStep::kRelocalize,
                  "relocalize: home to " + nodeName(chosen) + " (d_corr " + formatNumber(similarity) + ")");
  }
  // No view is similar enough: the nearest node by the estimate, with its metric vector.
  double best = 0.0;
  const NodeId nearest =
      planner_detail::nearestCandidate(mapper_->graph(), candidates, pose.position(), failed_targets_, &best);
  if (nearest < 0) return relocalize(view);  // an empty region: the next attempt widens it
  return homeTo(nearest, ExplorationStep::kRelocalize,
                "relocalize: home to the nearest " + nodeName(nearest) + " (" + formatNumber(std::round(100 * best)) +
                    " cm by the estimate)");
}

void ExplorationPlanner::optimizeIfDue() {
  const int n = mapper_->graph().nodeCount();
  if (options_.optimize_every_nodes <= 0 || n == 0 || n % options_.optimize_every_nodes != 0) return;
  try {
    mapper_->optimize(options_.optimize_method);
  } catch (const InvalidArgument& e) {
    noteError(e);
  }
}
std::vector<NodeId> ExplorationPlanner::reachable(NodeId from, int max_hops) const {
  const ViewGraph& g = mapper_->graph();
  std::vector<int> hops(static_cast<std::size_t>(g.nodeCount()), -1);
  std::vector<NodeId> out{from};
  hops[static_cast<std::size_t>(from)] = 0;
  for (std::size_t q = 0; q < out.size(); ++q) {
    const NodeId u = out[q];
    if (max_hops >= 0 && hops[static_cast<std::size_t>(u)] >= max_hops) continue;
    for (NodeId v : g.traversableNeighbours(u)) {
      if (hops[static_cast<std::size_t>(v)] >= 0) continue;
      hops[static_cast<std::size_t>(v)] = hops[static_cast<std::size_t>(u)] + 1;
      out.push_back(v);
    }
  }
  return out;
}

ExplorationPlanner::RouteTree ExplorationPlanner::routeTree(NodeId from, NodeId to, double non_traversable_weight,
                                                           const std::set<std::pair<NodeId, NodeId>>* skip) const {
  const ViewGraph& g = mapper_->graph();
  const std::size_t n = static_cast<std::size_t>(g.nodeCount());
  RouteTree tree{std::vector<double>(n, std::numeric_limits<double>::infinity()), std::vector<NodeId>(n, -1)};
  using Item = std::pair<double, NodeId>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  tree.cost[static_cast<std::size_t>(from)] = 0.0;
  queue.push({0.0, from});
  while (!queue.empty()) {
    const auto [c, u] = queue.top();
    queue.pop();
    if (c > tree.cost[static_cast<std::size_t>(u)]) continue;
    if (u == to) break;
    for (NodeId v : g.neighbours(u)) {
      const bool traversable = g.findEdge(u, v)->kind == EdgeKind::kTraversable;
      if (!traversable && (!std::isfinite(non_traversable_weight) ||
                           (skip != nullptr && skip->count({std::min(u, v), std::max(u, v)}) != 0))) {
        continue;
      }
      // §4: the number of measurements on an edge is its weight, so routes spread the measurements.
      const double w = std::max(1, mapper_->measurementsOn(u, v)) + (traversable ? 0.0 : non_traversable_weight);
      if (c + w < tree.cost[static_cast<std::size_t>(v)]) {
        tree.cost[static_cast<std::size_t>(v)] = c + w;
        tree.parent[static_cast<std::size_t>(v)] = u;
        queue.push({c + w, v});
      }
    }
  }
  return tree;
}

namespace {

std::vector<NodeId> routeFromTree(const std::vector<NodeId>& parent, NodeId to) {
  std::vector<NodeId> route;
  for (NodeId v = to; v != -1; v = parent[static_cast<std::size_t>(v)]) route.push_back(v);
  std::reverse(route.begin(), route.end());
  return route;
}

// A failed edge is retried only where no route over traversable edges is left: it weighs as much as
// this many measured edges.
constexpr double kRetryEdgeWeight = 1000.0;

}  // namespace

std::vector<NodeId> ExplorationPlanner::planRoute(NodeId from, NodeId to) {
  const RouteTree tree = routeTree(from, to, std::numeric_limits<double>::infinity());
  if (!std::isfinite(tree.cost[static_cast<std::size_t>(to)])) return {};
  return routeFromTree(tree.parent, to);
}

bool ExplorationPlanner::untriedTarget(NodeId node) const {
  const auto it = direct_failures_.find(node);
  return failed_targets_.count(node) == 0 && (it == direct_failures_.end() || it->second < 2);
}

std::vector<NodeId> ExplorationPlanner::retryRouteToExtendable(NodeId from) {
  const RouteTree tree = routeTree(from, -1, kRetryEdgeWeight, &retried_edges_);
  NodeId best = -1;
  for (const ViewNode& v : mapper_->graph().nodes()) {
    const double c = tree.cost[static_cast<std::size_t>(v.id)];
    if (v.id == from || !std::isfinite(c) || !untriedTarget(v.id)) continue;
    if ((best < 0 || c < tree.cost[static_cast<std::size_t>(best)]) && extendable(v.id)) best = v.id;
  }
  return best < 0 ? std::vector<NodeId>{} : routeFromTree(tree.parent, best);
}

ExplorationRequest ExplorationPlanner::routeHop() {
  const NodeId from = route_[0];
  const NodeId to = route_[1];
  return homeTo(to, ExplorationStep::kFollow,
                "follow " + nodeName(from) + " -> " + nodeName(to) + " (" + toString(route_step_) + " at " +
                    nodeName(route_.back()) + ")");
}

ExplorationRequest ExplorationPlanner::followRouteTo(NodeId target, ExplorationStep step, NodeId other) {
  route_ = planRoute(status_.current_node, target);
  route_step_ = step;
  route_other_ = other;
  if (route_.empty()) return {};  // unreachable: the caller draws again
  if (route_.size() == 1) {
    route_.clear();
    return stepAtTarget(target);
  }
  return routeHop();
}

ExplorationRequest ExplorationPlanner::stepAtTarget(NodeId node) {
  const ViewGraph& g = mapper_->graph();
  switch (route_step_) {
    case ExplorationStep::kCloseLoop:
    case ExplorationStep::kVerify:
      if (route_other_ >= 0) {
        return homeTo(route_other_, route_step_,
                      std::string(toString(route_step_)) + ": " + nodeName(node) + " -> " + nodeName(route_other_));
      }
      if (!g.node(node).dead_end_bearings_rad.empty()) {
        return extendFrom(node, g.node(node).dead_end_bearings_rad.front(), ExplorationStep::kVerify);
      }
      break;
    case ExplorationStep::kRefine:
      if (auto anchor = anchorLoop(node)) return *anchor;
      return extendFrom(node, openAngle(node, false).bisector_rad, route_step_);
    case ExplorationStep::kExtend:
      if (auto anchor = anchorLoop(node)) return *anchor;
      return extendFrom(node, openAngle(node, true).bisector_rad, route_step_);
    default:
      break;
  }
  return drawStep();
}

ExplorationRequest ExplorationPlanner::drawStep() {
  const NodeId n = status_.current_node;
  const ViewGraph& g = mapper_->graph();
  // The end of exploration: no extendable node is left in reach.
  const std::vector<NodeId> component = reachable(n, -1);
  NodeId nearest_extendable = -1;
  for (NodeId v : component) {  // breadth-first order: the first is the nearest in hops
    if (extendable(v)) {
      nearest_extendable = v;
      break;
    }
  }
  if (nearest_extendable < 0 && options_.retry_failed_edges) {
    // None over traversable edges: a route over the edges trials failed on too (a failure may have been
    // an avoidance episode, and the edge was driven once) to the nearest extendable node so reached …
    const std::vector<NodeId> retry = retryRouteToExtendable(n);
    if (retry.size() > 1) {
      ++direct_failures_[retry.back()];  // counted as tried until the robot gets there
      for (std::size_t h = 0; h + 1 < retry.size(); ++h) {  // each failed edge is retried once
        const ViewEdge* e = g.findEdge(retry[h], retry[h + 1]);
        if (e != nullptr && e->kind == EdgeKind::kNonTraversable) {
          retried_edges_.insert({std::min(retry[h], retry[h + 1]), std::max(retry[h], retry[h + 1])});
        }
      }
      route_ = retry;
      route_step_ = ExplorationStep::kExtend;
      route_other_ = -1;
      return routeHop();
    }
  }
  if (nearest_extendable < 0) {
    // … else the nearest extendable node anywhere, straight by its metric vector.
    NodeId nearest = -1;
    double best = std::numeric_limits<double>::infinity();
    const Eigen::Vector2d here = g.node(n).pose.position();
    for (const ViewNode& v : g.nodes()) {
      const double d = (v.pose.position() - here).norm();
      const ViewEdge* e = g.findEdge(n, v.id);
      if (v.id != n && d < best && untriedTarget(v.id) &&
          (e == nullptr || e->kind == EdgeKind::kTraversable) && extendable(v.id)) {
        best = d;
        nearest = v.id;
      }
    }
    if (nearest < 0) return finish("explored");
    ++direct_failures_[nearest];  // counted as tried until the robot gets there
    route_ = {n, nearest};
    route_step_ = ExplorationStep::kExtend;
    route_other_ = -1;
    return homeTo(nearest, ExplorationStep::kFollow,
                  "no route: straight to the nearest extendable " + nodeName(nearest) + " (" +
                      formatNumber(std::round(100 * best)) + " cm)");
  }

  for (int attempt = 0; attempt < 8; ++attempt) {
    const std::vector<NodeId> focus = reachable(n, options_.focus_hops);
    std::vector<NodeId> extend, refine, verify;
    std::vector<std::pair<NodeId, NodeId>> loops, non_edges;
    for (NodeId v : focus) {
      if (extendable(v)) extend.push_back(v);
      const OpenAngle open = openAngle(v, false);
      if (open.gap_rad >= options_.refine_angle_rad && tried_refine_.count(v) == 0) refine.push_back(v);
      if (!g.node(v).dead_end_bearings_rad.empty() && tried_verify_.count(v) == 0) verify.push_back(v);
      const std::vector<double> bearings = bearingsOf(v, false);
      for (const ViewNode& w : g.nodes()) {
        if (w.id == v) continue;
        const ViewEdge* e = g.findEdge(v, w.id);
        const std::pair<NodeId, NodeId> key{std::min(v, w.id), std::max(v, w.id)};
        if (tried_pairs_.count(key) != 0) continue;
        if (e != nullptr) {
          if (e->kind == EdgeKind::kNonTraversable && v < w.id) non_edges.push_back({v, w.id});
          continue;
        }
        const Eigen::Vector2d d = w.pose.position() - g.node(v).pose.position();
        if (d.norm() > options_.loop_distance_m || d.norm() < 1e-3) continue;
        if (directionOpen(bearings, std::atan2(d.y(), d.x()), options_.min_leg_gap_rad)) loops.push_back({v, w.id});
      }
    }
    // Extension keeps its share of the steps while any extendable node is in reach: when the focus
    // region holds none, the nearest one (in hops) supports it. Consolidation (close / verify / refine)
    // alone would otherwise keep the robot busy in the focus region while the map's frontier waits.
    if (extend.empty()) extend.push_back(nearest_extendable);
    const double weights[4] = {loops.empty() ? 0.0 : options_.p_close_loop,
                               extend.empty() ? 0.0 : options_.p_extend,
                               (verify.empty() && non_edges.empty()) ? 0.0 : options_.p_verify,
                               refine.empty() ? 0.0 : options_.p_refine};
    const double total = weights[0] + weights[1] + weights[2] + weights[3];
    ExplorationRequest r;
    if (total <= 0.0) {
      r = followRouteTo(nearest_extendable, ExplorationStep::kExtend);
    } else {
      double u = rng_.uniform(0.0, total);
      int kind = 0;
      while (kind < 3 && u >= weights[kind]) u -= weights[kind++];
      if (weights[kind] <= 0.0) kind = weights[1] > 0.0 ? 1 : 0;  // rounding at the top end
      if (kind == 0) {
        const auto pair = loops[static_cast<std::size_t>(rng_.uniformInt(0, static_cast<int>(loops.size()) - 1))];
        tried_pairs_.insert({std::min(pair.first, pair.second), std::max(pair.first, pair.second)});
        r = followRouteTo(pair.first, ExplorationStep::kCloseLoop, pair.second);
      } else if (kind == 1) {
        r = followRouteTo(extend[static_cast<std::size_t>(rng_.uniformInt(0, static_cast<int>(extend.size()) - 1))],
                          ExplorationStep::kExtend);
      } else if (kind == 2) {
        const int count = static_cast<int>(verify.size() + non_edges.size());
        const int pick = rng_.uniformInt(0, count - 1);
        if (pick < static_cast<int>(verify.size())) {
          const NodeId v = verify[static_cast<std::size_t>(pick)];
          tried_verify_.insert(v);
          r = followRouteTo(v, ExplorationStep::kVerify);
        } else {
          const auto pair = non_edges[static_cast<std::size_t>(pick) - verify.size()];
          tried_pairs_.insert(pair);
          r = followRouteTo(pair.first, ExplorationStep::kVerify, pair.second);
        }
      } else {
        const NodeId v = refine[static_cast<std::size_t>(rng_.uniformInt(0, static_cast<int>(refine.size()) - 1))];
        tried_refine_.insert(v);
        r = followRouteTo(v, ExplorationStep::kRefine);
      }
    }
    if (r.type != ExplorationRequest::Type::kFinished || status_.finished) return r;
  }
  return finish("explored");
}

}  // namespace vgn
