// The explorer node's options (config/explorer.yaml): the exploration planner's (section `planner`,
// exploration/exploration_planner.h) and the node's own. Plain struct with unit-suffixed fields, parsed
// from a YAML mapping (the node's private parameters, converted by param_loader.h, or a shipped config
// file in tests). No ROS include here.
#pragma once

#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

#include "view_graph_nav/exploration/exploration_planner.h"
#include "view_graph_nav/exploration/route_planner.h"

namespace vgn {

struct ExplorerNodeOptions {
  ExplorationOptions planner;        // planner.relative_integrator from the motion_model section
  RoutePlannerOptions routes;        // the navigate action's route planner and follower (section `routes`)
  double navigate_timeout_s = 3600.0;  // sim time per navigate goal, then it ends (time_limit)
  std::uint64_t seed = 4;            // the planner's random exploration steps
  std::string robot_file;            // the IR sensors' bearings (planner max_clearance_moves); empty: Khepera's
  double settle_s = 0.3;             // after a move or homing trial, before the view counts (sim time)
  double move_timeout_s = 120.0;     // sim time per move goal (then cancelled: a failed move)
  double home_timeout_s = 600.0;     // sim time per home goal (then cancelled: a failed trial)
  double snapshot_timeout_s = 10.0;  // sim time to wait for a settled snapshot before the goal ends
  double service_wait_s = 2.0;       // wall time a mapper call waits for a service not advertised yet
  double state_rate_hz = 2.0;        // feedback, ~state, route and ~focus_region while a request runs
  double coverage_radius_m = 0.25;   // feedback coverage_estimate_m2: area within this of the nodes
  double coverage_cell_m = 0.02;
  std::string map_frame = "map";
  std::string add_node_service = "add_node";
  std::string add_relation_service = "add_relation";
  std::string mark_edge_service = "mark_edge";
  std::string get_graph_service = "get_graph";
  std::string localize_service = "localize";
  std::string recalibrate_service = "recalibrate";
  std::string optimize_service = "optimize";
};

// Keys: the fields above (seed, robot_file, settle_s, …, *_service), planner: {the keys of parseExplorationOptions},
// routes: {the keys of parseRoutePlannerOptions},
// motion_model: {alpha1..alpha4, segment_length_m, segment_angle_deg} (other keys there are ignored, so
// the odometry node's YAML can be loaded into it). Throws ConfigError naming the first offending key.
ExplorerNodeOptions parseExplorerNodeOptions(const YAML::Node& node, const std::string& source);

}  // namespace vgn
