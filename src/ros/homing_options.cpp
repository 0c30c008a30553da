#include "view_graph_nav/ros/homing_options.h"

#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/ros/node_keys.h"

namespace vgn {

HomingNodeOptions parseHomingNodeOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  markNodeKeys(r);
  HomingNodeOptions o;
  o.robot_file = r.requiredString("robot_file");
  o.seed = r.seed("seed", o.seed);
  o.get_graph_service = r.optionalString("get_graph_service", o.get_graph_service);
  o.controller = parseHomingControllerOptions(r);
  r.finish();
  return o;
}

}  // namespace vgn
