#include "view_graph_nav/ros/reconstruction_driver_options.h"

#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/ros/node_keys.h"

namespace vgn {

ReconstructionDriverOptions parseReconstructionDriverOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  markNodeKeys(r);
  ReconstructionDriverOptions o;
  o.arena_file = r.requiredString("arena_file");
  o.robot_file = r.requiredString("robot_file");
  o.output_dir = r.requiredString("output_dir");
  o.seed = r.seed("seed", o.seed);
  o.settle_s = r.nonNegativeDouble("settle_s", o.settle_s);
  o.move_timeout_s = r.positiveDouble("move_timeout_s", o.move_timeout_s);
  parseReconstructionOptions(r, &o.experiment);
  r.finish();
  return o;
}

}  // namespace vgn
