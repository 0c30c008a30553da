// Route planning on a learned view graph (§5.2, Fig. 10): the graph is converted into one that allows
// efficient and secure routes, then Dijkstra plans on it.
//
// Skeleton graph (Fig. 10b): every node with a dead-end edge (assumed near an obstacle, where narrow
// passages need frequent recalibration) plus the first neighbours of those nodes (over traversable
// edges), with the learned traversable edges among them. It falls apart into clusters around obstacles.
//
// Shortcuts (Fig. 10c). The paper: "starting from the first node of the route we add each node within the
// maximum allowed distance for a shortcut and link these nodes to their nearest neighbor, while
// neighborhood is now measured by the Euclidean distance." Read here as a growth from the route's start
// (the only reading under which the clusters of Fig. 10b join into one routable graph, and under which the
// result depends on the start as the caption's "using the center node as the start" implies):
//   R = the start node and its skeleton cluster;
//   repeat: among the nodes not yet in R — skeleton nodes, the start and the target — take the one
//   nearest (Euclidean, embedding positions) to R; if that distance is at most max_shortcut_distance_m,
//   link it to its nearest neighbour in R by a shortcut edge and add it and its skeleton cluster to R;
//   otherwise stop.
// A node in a cluster farther than the maximum shortcut distance from everything grown so far stays
// unreachable (the planner says so). Each added node gets exactly one shortcut: to its nearest neighbour
// in R at the time it is added (Prim's order, so that link is also the shortest one available).
// With shortcut_links = "all" (the default) every pair of nodes of R within the maximum shortcut distance
// is linked as well: the reached set is the same, but routes are no longer bound to the tree of
// nearest-neighbour links and the exploration's winding learned edges. On the learned graphs of the
// cluttered 9 m² arena nearly every node has a dead end, the skeleton is one large cluster and the
// letter's single links leave routes 3-10x longer than the shortest path (README, "Route following").
//
// Weights: metric length L plus a penalty that grows with the leg's predicted position variance
// σ²(L) = a·L + b·L² (a: translation noise, b: heading uncertainty at the leg's start), i.e.
// w(L) = L + variance_weight_per_m · σ²(L); long blind legs cost more than their length, so routes prefer
// intermediate nodes where the path integrator is recalibrated. Shortcut weights are multiplied by
// shortcut_cost_factor (≥ 1).
#pragma once

#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/graph/view_graph.h"

namespace vgn {

struct RoutePlannerOptions {
  double max_shortcut_distance_m = 0.6;
  // "nearest": each node added by the growth gets one shortcut, to its nearest reached node (the
  // sentence's letter); "all": in addition every pair of reached nodes within max_shortcut_distance_m is
  // linked (same reached set; see the top).
  std::string shortcut_links = "all";
  double leg_variance_per_m_m2 = 1e-4;   // a: m² of position variance per metre of blind leg
  double leg_variance_per_m2 = 0.01;     // b: m² per m² (heading uncertainty ≈ 5.7° at the leg's start)
  double variance_weight_per_m = 25.0;   // cost in metres per m² of predicted variance
  double max_goal_distance_m = 0.3;      // a goal position farther than this from every node is off the map
  int max_replans = 6;                   // after this many replans the route ends with replan_limit
  // Route following: a failed leg blocks the shortcuts from its start node within this angle of its
  // bearing (learned edges stay); 0 blocks the failed link only.
  double failed_leg_sector_rad = degToRad(30.0);
  // Dijkstra multiplies a shortcut's weight by this (learned edges: 1). The follower raises it to
  // 2^(failed legs) for the rest of a route, so that after failures the routes keep to driven edges.
  double shortcut_cost_factor = 1.0;
  int max_localize_attempts = 4;         // homing trials to re-localise after a failed leg
  double localize_similarity = 0.85;     // d_corr a localisation candidate must reach
  double localize_radius_m = 0.2;        // the first localisation region (doubles with every attempt)
  double localize_mahalanobis2 = 5.99;
  // Which of the candidates above localize_similarity a re-localisation homes to: `nearest` (by the
  // estimate) or the most `similarity`-alike — as ExplorationOptions::localize_choice; in a cluttered
  // arena the most similar view is often a look-alike a metre away.
  std::string localize_choice = "nearest";

  // Throws InvalidArgument naming the first offending field.
  void validate() const;
};

// Keys as the fields above; unknown keys refused; the result is validated (ConfigError).
RoutePlannerOptions parseRoutePlannerOptions(const YamlReader& reader);

using NodePair = std::pair<NodeId, NodeId>;  // (min, max)
NodePair nodePair(NodeId a, NodeId b);

struct RouteLink {
  NodeId a = -1;
  NodeId b = -1;
  bool shortcut = false;  // false: a learned edge of the skeleton
  double length_m = 0.0;
};

// The graph routes are planned on.
struct RouteGraph {
  NodeId start = -1;
  std::set<NodeId> skeleton;  // Fig. 10b
  std::set<NodeId> nodes;     // reached from the start: skeleton clusters and shortcut nodes
  std::vector<RouteLink> links;
};

// The skeleton's nodes (Fig. 10b).
std::set<NodeId> skeletonNodes(const ViewGraph& graph);

// The skeleton with the shortcuts grown from `start` (see the top); `target` (−1: none) is a candidate
// besides the skeleton nodes. `blocked` links (failed legs) are left out, learned or shortcut alike.
// Throws InvalidArgument on an unknown start or target.
RouteGraph buildRouteGraph(const ViewGraph& graph, NodeId start, NodeId target, const RoutePlannerOptions& options,
                           const std::set<NodePair>& blocked = {});

// σ²(L) and w(L) of the top.
double predictedLegVariance(double length_m, const RoutePlannerOptions& options);
double legCost(double length_m, const RoutePlannerOptions& options);

struct RoutePlan {
  bool ok = false;
  std::string reason;          // when !ok: unknown_node, unreachable (with the details)
  std::vector<NodeId> nodes;   // start first, target last
  std::vector<bool> shortcut;  // per leg (size nodes − 1)
  double length_m = 0.0;
  double cost = 0.0;
  RouteGraph graph;
};

// Dijkstra from start to target on buildRouteGraph(graph, start, target, …).
RoutePlan planRoute(const ViewGraph& graph, NodeId start, NodeId target, const RoutePlannerOptions& options,
                    const std::set<NodePair>& blocked = {});

// A navigation goal: a node id, or a position in the map frame (the nearest node is the target).
struct NavigationGoal {
  NodeId node = -1;
  std::optional<Eigen::Vector2d> position_map;
};

struct GoalResolution {
  NodeId node = -1;          // −1 when refused
  std::string reason;        // when refused: empty_graph, unknown_node, off_map (with the distances)
  double distance_m = 0.0;   // goal position to the node (0 for a node goal)
};

GoalResolution resolveGoal(const ViewGraph& graph, const NavigationGoal& goal, double max_goal_distance_m);

}  // namespace vgn
