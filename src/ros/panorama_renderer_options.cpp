#include "view_graph_nav/ros/panorama_renderer_options.h"

#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/ros/node_keys.h"

namespace vgn {

PanoramaRendererOptions parsePanoramaRendererOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  markNodeKeys(r);
  PanoramaRendererOptions o;
  o.arena_file = r.requiredString("arena_file");
  o.robot_file = r.requiredString("robot_file");
  o.rate_hz = r.positiveDouble("rate_hz", o.rate_hz);
  o.seed = r.seed("seed", o.seed);
  o.image_rows = r.positiveInt("image_rows", o.image_rows);
  o.frame_id = r.optionalString("frame_id", o.frame_id);
  r.finish();
  return o;
}

}  // namespace vgn
