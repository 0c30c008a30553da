#include "view_graph_nav/exploration/route_planner.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <queue>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/validation.h"

namespace vgn {

namespace {

constexpr const char* kWhere = "RoutePlannerOptions";

Eigen::Vector2d positionOf(const ViewGraph& g, NodeId n) { return g.node(n).pose.position(); }

// The learned traversable edges among skeleton nodes, not blocked, as an adjacency list.
std::map<NodeId, std::vector<NodeId>> skeletonAdjacency(const ViewGraph& g, const std::set<NodeId>& skeleton,
                                                       const std::set<NodePair>& blocked) {
  std::map<NodeId, std::vector<NodeId>> adj;
  for (const ViewEdge& e : g.edges()) {
    if (e.kind != EdgeKind::kTraversable || skeleton.count(e.a) == 0 || skeleton.count(e.b) == 0) continue;
    if (blocked.count(nodePair(e.a, e.b)) != 0) continue;
    adj[e.a].push_back(e.b);
    adj[e.b].push_back(e.a);
  }
  return adj;
}

}  // namespace

void RoutePlannerOptions::validate() const {
  requirePositive(kWhere, "max_shortcut_distance_m", max_shortcut_distance_m);
  requireNonNegative(kWhere, "leg_variance_per_m_m2", leg_variance_per_m_m2);
  requireNonNegative(kWhere, "leg_variance_per_m2", leg_variance_per_m2);
  requireNonNegative(kWhere, "variance_weight_per_m", variance_weight_per_m);
  requirePositive(kWhere, "max_goal_distance_m", max_goal_distance_m);
  if (shortcut_links != "nearest" && shortcut_links != "all") {
    throwExpected(kWhere, "shortcut_links", "nearest or all", "'" + shortcut_links + "'");
  }
  requireAtLeast(kWhere, "max_replans", max_replans, 0);
  if (!(failed_leg_sector_rad >= 0.0 && failed_leg_sector_rad <= kPi)) {
    throwExpected(kWhere, "failed_leg_sector", "an angle in [0, 180] degrees", formatNumber(radToDeg(failed_leg_sector_rad)));
  }
  requireAtLeast(kWhere, "max_localize_attempts", max_localize_attempts, 1);
  if (!(localize_similarity >= -1.0 && localize_similarity <= 1.0)) {
    throwExpected(kWhere, "localize_similarity", "a number in [-1, 1]", formatNumber(localize_similarity));
  }
  requirePositive(kWhere, "localize_radius_m", localize_radius_m);
  requireAtLeast(kWhere, "shortcut_cost_factor", shortcut_cost_factor, "1", 1.0);
  requireNonNegative(kWhere, "localize_mahalanobis2", localize_mahalanobis2);
  if (localize_choice != "similarity" && localize_choice != "nearest") {
    throwExpected(kWhere, "localize_choice", "similarity or nearest", "'" + localize_choice + "'");
  }
}

RoutePlannerOptions parseRoutePlannerOptions(const YamlReader& r) {
  RoutePlannerOptions o;
  o.max_shortcut_distance_m = r.positiveDouble("max_shortcut_distance_m", o.max_shortcut_distance_m);
  o.shortcut_links = r.optionalString("shortcut_links", o.shortcut_links);
  o.leg_variance_per_m_m2 = r.nonNegativeDouble("leg_variance_per_m_m2", o.leg_variance_per_m_m2);
  o.leg_variance_per_m2 = r.nonNegativeDouble("leg_variance_per_m2", o.leg_variance_per_m2);
  o.variance_weight_per_m = r.nonNegativeDouble("variance_weight_per_m", o.variance_weight_per_m);
  o.max_goal_distance_m = r.positiveDouble("max_goal_distance_m", o.max_goal_distance_m);
  o.max_replans = r.optionalInt("max_replans", o.max_replans);
  o.failed_leg_sector_rad = degToRad(r.nonNegativeDouble("failed_leg_sector_deg", radToDeg(o.failed_leg_sector_rad)));
  o.max_localize_attempts = r.positiveInt("max_localize_attempts", o.max_localize_attempts);
  o.localize_similarity = r.optionalDouble("localize_similarity", o.localize_similarity);
  o.localize_radius_m = r.positiveDouble("localize_radius_m", o.localize_radius_m);
  o.localize_mahalanobis2 = r.nonNegativeDouble("localize_mahalanobis2", o.localize_mahalanobis2);
  o.localize_choice = r.optionalString("localize_choice", o.localize_choice);
  r.finish();
  rethrowAsConfigError(r.source(), [&] { o.validate(); });
  return o;
}

NodePair nodePair(NodeId a, NodeId b) { return {std::min(a, b), std::max(a, b)}; }

std::set<NodeId> skeletonNodes(const ViewGraph& g) {
  std::set<NodeId> out;
  for (const ViewNode& n : g.nodes()) {
    if (n.dead_end_bearings_rad.empty()) continue;
    out.insert(n.id);
    for (NodeId m : g.traversableNeighbours(n.id)) out.insert(m);
  }
  return out;
}

RouteGraph buildRouteGraph(const ViewGraph& g, NodeId start, NodeId target, const RoutePlannerOptions& options,
                           const std::set<NodePair>& blocked) {
  if (!g.hasNode(start)) throw InvalidArgument("buildRouteGraph: unknown start node " + std::to_string(start));
  if (target != -1 && !g.hasNode(target)) {
    throw InvalidArgument("buildRouteGraph: unknown target node " + std::to_string(target));
  }
  RouteGraph rg;
  rg.start = start;
  rg.skeleton = skeletonNodes(g);
  const auto adj = skeletonAdjacency(g, rg.skeleton, blocked);
  for (const auto& [a, ns] : adj) {
    for (NodeId b : ns) {
      if (a < b) rg.links.push_back({a, b, false, (positionOf(g, a) - positionOf(g, b)).norm()});
    }
  }
  std::set<NodeId> candidates = rg.skeleton;
  candidates.insert(start);
  if (target >= 0) candidates.insert(target);

  // Prim's growth from the start: best[c] = nearest node of R (unblocked link) and its distance.
  std::map<NodeId, std::pair<double, NodeId>> best;
  for (NodeId c : candidates) best[c] = {std::numeric_limits<double>::infinity(), -1};
  auto addCluster = [&](NodeId seed) {
    std::vector<NodeId> stack{seed};
    while (!stack.empty()) {
      const NodeId u = stack.back();
      stack.pop_back();
      if (!rg.nodes.insert(u).second) continue;
      best.erase(u);
      for (auto& [c, nearest] : best) {
        if (blocked.count(nodePair(c, u)) != 0) continue;
        const double d = (positionOf(g, c) - positionOf(g, u)).norm();
        if (d < nearest.first) nearest = {d, u};
      }
      const auto it = adj.find(u);
      if (it != adj.end()) stack.insert(stack.end(), it->second.begin(), it->second.end());
    }
  };
  addCluster(start);
  while (!best.empty()) {
    auto next = best.begin();
    for (auto it = best.begin(); it != best.end(); ++it) {
      if (it->second.first < next->second.first) next = it;
    }
    if (!(next->second.first <= options.max_shortcut_distance_m)) break;
    const NodeId c = next->first;
    rg.links.push_back({c, next->second.second, true, next->second.first});
    addCluster(c);
  }
  if (options.shortcut_links == "all") {
    // Every pair of reached nodes within the shortcut distance, beyond the nearest-neighbour links.
    std::set<NodePair> linked;
    for (const RouteLink& l : rg.links) linked.insert(nodePair(l.a, l.b));
    const std::vector<NodeId> reached(rg.nodes.begin(), rg.nodes.end());
    for (std::size_t i = 0; i < reached.size(); ++i) {
      for (std::size_t j = i + 1; j < reached.size(); ++j) {
        const NodePair pair = nodePair(reached[i], reached[j]);
        if (linked.count(pair) != 0 || blocked.count(pair) != 0) continue;
        const double d = (positionOf(g, reached[i]) - positionOf(g, reached[j])).norm();
        if (d <= options.max_shortcut_distance_m) rg.links.push_back({pair.first, pair.second, true, d});
      }
    }
  }
  return rg;
}

double predictedLegVariance(double length_m, const RoutePlannerOptions& o) {
  return o.leg_variance_per_m_m2 * length_m + o.leg_variance_per_m2 * length_m * length_m;
}

double legCost(double length_m, const RoutePlannerOptions& o) {
  return length_m + o.variance_weight_per_m * predictedLegVariance(length_m, o);
}

RoutePlan planRoute(const ViewGraph& g, NodeId start, NodeId target, const RoutePlannerOptions& options,
                    const std::set<NodePair>& blocked) {
  RoutePlan plan;
  if (!g.hasNode(start) || !g.hasNode(target)) {
    plan.reason = "unknown_node: " + std::to_string(g.hasNode(start) ? target : start) + " is not in the graph";
    return plan;
  }
  plan.graph = buildRouteGraph(g, start, target, options, blocked);
  if (plan.graph.nodes.count(target) == 0) {
    // A target that the skeleton and its shortcuts do not reach (in open space, far from any dead end)
    // is still reachable over the edges the robot has driven: they join the route graph.
    std::set<NodePair> linked;
    for (const RouteLink& l : plan.graph.links) linked.insert(nodePair(l.a, l.b));
    for (const ViewEdge& e : g.edges()) {
      const NodePair pair = nodePair(e.a, e.b);
      if (e.kind != EdgeKind::kTraversable || blocked.count(pair) != 0 || linked.count(pair) != 0) continue;
      plan.graph.links.push_back({pair.first, pair.second, false, (positionOf(g, e.a) - positionOf(g, e.b)).norm()});
    }
    std::map<NodeId, std::vector<NodeId>> adjacency;
    for (const RouteLink& l : plan.graph.links) {
      adjacency[l.a].push_back(l.b);
      adjacency[l.b].push_back(l.a);
    }
    std::vector<NodeId> stack(plan.graph.nodes.begin(), plan.graph.nodes.end());
    while (!stack.empty()) {
      const NodeId u = stack.back();
      stack.pop_back();
      for (NodeId v : adjacency[u]) {
        if (plan.graph.nodes.insert(v).second) stack.push_back(v);
      }
    }
  }
  if (plan.graph.nodes.count(target) == 0) {
    plan.reason = "unreachable: node " + std::to_string(target) + " is farther than max_shortcut_distance_m (" +
                  formatNumber(options.max_shortcut_distance_m) + " m) from the route graph grown from node " +
                  std::to_string(start) + " and not connected to it by learned edges";
    return plan;
  }
  std::map<NodeId, std::vector<std::pair<NodeId, const RouteLink*>>> adj;
  for (const RouteLink& l : plan.graph.links) {
    adj[l.a].push_back({l.b, &l});
    adj[l.b].push_back({l.a, &l});
  }
  std::map<NodeId, double> dist;
  std::map<NodeId, std::pair<NodeId, const RouteLink*>> previous;
  using Item = std::pair<double, NodeId>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  dist[start] = 0.0;
  queue.push({0.0, start});
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > dist[u]) continue;
    if (u == target) break;
    for (const auto& [v, link] : adj[u]) {
      const double nd = d + legCost(link->length_m, options) * (link->shortcut ? options.shortcut_cost_factor : 1.0);
      const auto it = dist.find(v);
      if (it == dist.end() || nd < it->second) {
        dist[v] = nd;
        previous[v] = {u, link};
        queue.push({nd, v});
      }
    }
  }
  if (dist.count(target) == 0) {  // cannot happen: the route graph is connected by construction
    plan.reason = "unreachable: no path from node " + std::to_string(start) + " to node " + std::to_string(target);
    return plan;
  }
  plan.cost = dist[target];
  std::vector<bool> shortcut;
  for (NodeId n = target; n != start; n = previous[n].first) {
    plan.nodes.push_back(n);
    shortcut.push_back(previous[n].second->shortcut);
    plan.length_m += previous[n].second->length_m;
  }
  plan.nodes.push_back(start);
  std::reverse(plan.nodes.begin(), plan.nodes.end());
  plan.shortcut.assign(shortcut.rbegin(), shortcut.rend());
  plan.ok = true;
  return plan;
}

GoalResolution resolveGoal(const ViewGraph& g, const NavigationGoal& goal, double max_goal_distance_m) {
  GoalResolution r;
  if (g.nodeCount() == 0) {
    r.reason = "empty_graph: the map has no nodes";
    return r;
  }
  if (!goal.position_map) {
    if (!g.hasNode(goal.node)) {
      r.reason = "unknown_node: node " + std::to_string(goal.node) + " is not in the graph (" +
                 std::to_string(g.nodeCount()) + " nodes)";
      return r;
    }
    r.node = goal.node;
    return r;
  }
  const Eigen::Vector2d p = *goal.position_map;
  if (!p.allFinite()) {
    r.reason = "invalid_goal: the position is not finite";
    return r;
  }
  NodeId nearest = -1;
  double best = std::numeric_limits<double>::infinity();
  for (const ViewNode& n : g.nodes()) {
    const double d = (n.pose.position() - p).norm();
    if (d < best) {
      best = d;
      nearest = n.id;
    }
  }
  r.distance_m = best;
  if (best > max_goal_distance_m) {
    r.reason = "off_map: position (" + formatNumber(p.x()) + ", " + formatNumber(p.y()) + ") is " + formatNumber(best) +
               " m from the nearest node " + std::to_string(nearest) + " (max_goal_distance_m " +
               formatNumber(max_goal_distance_m) + ")";
    return r;
  }
  r.node = nearest;
  return r;
}

}  // namespace vgn
