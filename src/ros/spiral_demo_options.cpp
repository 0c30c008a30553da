#include "view_graph_nav/ros/spiral_demo_options.h"

#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/ros/node_keys.h"

namespace vgn {

SpiralDemoOptions parseSpiralDemoOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  markNodeKeys(r);
  SpiralDemoOptions o;
  o.turn_spacing_m = r.positiveDouble("turn_spacing_m", o.turn_spacing_m);
  o.start_radius_m = r.positiveDouble("start_radius_m", o.start_radius_m);
  o.max_radius_m = r.positiveDouble("max_radius_m", o.max_radius_m);
  o.speed_m_per_s = r.positiveDouble("speed_m_per_s", o.speed_m_per_s);
  o.lookahead_m = r.positiveDouble("lookahead_m", o.lookahead_m);
  o.record_spacing_m = r.positiveDouble("record_spacing_m", o.record_spacing_m);
  o.time_limit_s = r.positiveDouble("time_limit_s", o.time_limit_s);
  o.output_dir = r.requiredString("output_dir");
  o.arena_file = r.requiredString("arena_file");
  r.finish();
  if (o.max_radius_m <= o.start_radius_m) {
    r.fail("max_radius_m", "a radius larger than start_radius_m (" + std::to_string(o.start_radius_m) + ")",
           std::to_string(o.max_radius_m));
  }
  return o;
}

}  // namespace vgn
