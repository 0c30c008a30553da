// Route following in process (§5.2, Figs 10b, 10c and 11): on a learned view graph, routes from the node
// nearest the arena's centre to seeded random target nodes, each followed by the RouteFollower on the
// in-process rig (in_process_rig.h) exactly as the explorer node's navigate action follows it.
//
// Each route starts with the robot placed at the start node's true recording pose (so its heading offset
// υ there is 0) and recalibrated at that node; the route ends when the follower finishes or at
// max_route_time_s. The evaluation uses the truth only: the final distance is the robot's true distance
// to the target node's true recording position, the path-length ratio the true driven length over the
// shortest collision-free path of the robot's disc between the same true positions, on an occupancy grid
// of the true arena (8-connected Dijkstra, then shortened by line-of-sight).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/experiments/exploration_run.h"
#include "view_graph_nav/exploration/route_follower.h"
#include "view_graph_nav/exploration/route_planner.h"
#include "view_graph_nav/graph/view_graph.h"
#include "view_graph_nav/sim/arena.h"

namespace vgn {

struct RouteRunOptions {
  ExplorationRunOptions run;     // the rig (and the exploration when no graph is given)
  RoutePlannerOptions routes;    // explorer.yaml, section `routes`
  int targets = 10;
  double max_route_time_s = 1800.0;  // sim time per route

  void validate() const;  // InvalidArgument naming the first offending field
};

// loadExplorationRunOptions(config_dir) plus explorer.yaml's `routes` section (defaults when absent).
RouteRunOptions loadRouteRunOptions(const std::string& config_dir);

struct RouteRecord {
  NodeId start = -1;
  NodeId target = -1;
  RouteFollowerStatus status;
  double final_distance_m = 0.0;  // robot (true) to the target's true recording position
  double driven_m = 0.0;          // true path length
  double shortest_m = 0.0;        // shortest collision-free path of the robot's disc (0: none found)
  double sim_time_s = 0.0;
  std::vector<Eigen::Vector2d> trajectory;  // true positions (world frame)
  std::vector<std::string> events;          // "t_s,event,node,detail", t since the route's start
};

struct RoutesRecord {
  Arena arena;
  std::uint64_t seed = 0;
  ViewGraph graph;                 // the graph routes were planned on (map frame)
  std::vector<Pose2> node_truth;   // true recording pose of each node (world frame), by id
  NodeId start = -1;
  RouteGraph route_graph;          // skeleton + shortcuts grown from the start (Figs 10b, 10c)
  std::vector<RouteRecord> routes;
  double robot_radius_m = 0.0;
  double wall_time_s = 0.0;
};

// The node whose true position is nearest the arena's centre (the paper's "center node").
NodeId centreNode(const std::vector<Pose2>& node_truth);

// Follows options.targets routes on `graph` (node_truth gives the true recording pose of every node).
// Targets are drawn from the seed among the nodes other than the start. Throws InvalidArgument on
// invalid options, a graph without nodes or node_truth of the wrong size.
RoutesRecord runRoutes(const Arena& arena, const RobotDescription& robot, const ViewGraph& graph,
                       const std::vector<Pose2>& node_truth, const RouteRunOptions& options, std::uint64_t seed);

// Shortest collision-free path length for a disc of `radius_m` between two points of the arena on a grid
// of `cell_m`; 0 when either end is not free or no path exists.
double shortestFreePath(const Arena& arena, const Eigen::Vector2d& from, const Eigen::Vector2d& to, double radius_m,
                        double cell_m = 0.02);

struct RoutesSummary {
  int routes = 0;
  int successes = 0;
  double success_rate = 0.0;
  double final_distance_median_cm = 0.0;  // successful routes
  double final_distance_max_cm = 0.0;
  double path_length_ratio_median = 0.0;  // successful routes with a shortest path
  double path_length_ratio_max = 0.0;
  int replans = 0;
  int failed_legs = 0;
  int avoidance_legs = 0;
  int skeleton_nodes = 0;
  int shortcuts = 0;  // of the route graph grown from the start
  double wall_time_s = 0.0;
};

RoutesSummary summarizeRoutes(const RoutesRecord& record);

// summary.yaml, routes.csv, events.csv (route,t_s,event,node,detail), fig10b.png (skeleton), fig10c.png (route graph and all routes), fig11.png (two
// routes in detail: planned nodes, replanned nodes, the driven trajectory).
void writeRouteResults(const RoutesRecord& record, const RoutesSummary& summary, const std::string& folder);

}  // namespace vgn
