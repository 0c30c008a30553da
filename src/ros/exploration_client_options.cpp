#include "view_graph_nav/ros/exploration_client_options.h"

#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/ros/node_keys.h"

namespace vgn {

ExplorationClientOptions parseExplorationClientOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  markNodeKeys(r);
  ExplorationClientOptions o;
  o.arena_file = r.requiredString("arena_file");
  o.robot_file = r.requiredString("robot_file");
  o.output_dir = r.requiredString("output_dir");
  o.max_nodes = r.optionalInt("max_nodes", o.max_nodes);
  if (o.max_nodes < 0) r.fail("max_nodes", "an integer >= 0 (0 = no budget)", std::to_string(o.max_nodes));
  o.max_time_s = r.nonNegativeDouble("max_time_s", o.max_time_s);
  o.seed = r.seed("seed", o.seed);
  o.sim_time_limit_s = r.positiveDouble("sim_time_limit_s", o.sim_time_limit_s);
  o.trajectory_sample_s = r.positiveDouble("trajectory_sample_s", o.trajectory_sample_s);
  o.server_wait_s = r.positiveDouble("server_wait_s", o.server_wait_s);
  o.save_graph_service = r.optionalString("save_graph_service", o.save_graph_service);
  o.map_frame = r.optionalString("map_frame", o.map_frame);
  o.odom_frame = r.optionalString("odom_frame", o.odom_frame);
  r.finish();
  return o;
}

}  // namespace vgn
