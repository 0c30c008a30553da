// The exploration client's options (config/exploration_client.yaml; the launch file sets the files and
// budgets). Plain struct with unit-suffixed fields, parsed from a YAML mapping. No ROS include here.
#pragma once

#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

namespace vgn {

struct ExplorationClientOptions {
  std::string arena_file;            // required (coverage, figures)
  std::string robot_file;            // required (the robot radius of the coverage grid)
  std::string output_dir;            // required
  int max_nodes = 0;                 // the explore goal's budgets (0 = none)
  double max_time_s = 0.0;
  std::uint64_t seed = 1;            // recorded in the result folder
  double sim_time_limit_s = 50000.0; // safety net: cancel the goal and write what there is
  double trajectory_sample_s = 0.5;  // sim time between trajectory samples
  double server_wait_s = 120.0;      // wall time to wait for the explore action and save_graph
  std::string save_graph_service = "save_graph";
  std::string map_frame = "map";
  std::string odom_frame = "odom";
};

// Keys: the fields above. Throws ConfigError naming the first offending key.
ExplorationClientOptions parseExplorationClientOptions(const YAML::Node& node, const std::string& source);

}  // namespace vgn
