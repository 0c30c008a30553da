#include "view_graph_nav/ros/odometry_options.h"

#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/ros/node_keys.h"

namespace vgn {

OdometryOptions parseOdometryOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  markNodeKeys(r);
  OdometryOptions o;
  o.robot_file = r.requiredString("robot_file");
  parseMotionModelKeys(r, &o.integrator);
  o.odom_frame = r.optionalString("odom_frame", o.odom_frame);
  o.base_frame = r.optionalString("base_frame", o.base_frame);
  o.publish_tf = r.optionalBool("publish_tf", o.publish_tf);
  o.max_plausible_wheel_speed_m_per_s =
      r.positiveDouble("max_plausible_wheel_speed_m_per_s", o.max_plausible_wheel_speed_m_per_s);
  r.finish();
  return o;
}

}  // namespace vgn
