#include "view_graph_nav/ros/graph_mapper_options.h"

#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/graph/mapper_options.h"
#include "view_graph_nav/ros/node_keys.h"

namespace vgn {

GraphMapperNodeOptions parseGraphMapperNodeOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  markNodeKeys(r);
  GraphMapperNodeOptions o;
  o.map_frame = r.optionalString("map_frame", o.map_frame);
  o.odom_frame = r.optionalString("odom_frame", o.odom_frame);
  o.tf_rate_hz = r.positiveDouble("tf_rate_hz", o.tf_rate_hz);
  o.tf_future_s = r.nonNegativeDouble("tf_future_s", o.tf_future_s);
  parseMapperSolverKeys(r, &o.solver);
  o.node_marker_size_m = r.positiveDouble("node_marker_size_m", o.node_marker_size_m);
  o.graph_file = r.optionalString("graph_file", o.graph_file);
  o.journal = r.optionalString("journal", o.journal);
  o.autoload = r.optionalBool("autoload", o.autoload);
  o.snapshot_pixels = r.positiveInt("snapshot_pixels", o.snapshot_pixels);
  r.finish();
  return o;
}

}  // namespace vgn
