#include "view_graph_nav/ros/arena_sim_options.h"

#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/ros/node_keys.h"

namespace vgn {

ArenaSimOptions parseArenaSimOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  markNodeKeys(r);
  ArenaSimOptions o;
  o.arena_file = r.requiredString("arena_file");
  o.robot_file = r.requiredString("robot_file");
  o.step_s = r.positiveDouble("step_s", o.step_s);
  o.real_time_factor = r.nonNegativeDouble("real_time_factor", o.real_time_factor);
  o.seed = r.seed("seed", o.seed);
  o.encoder_rate_hz = r.positiveDouble("encoder_rate_hz", o.encoder_rate_hz);
  o.ir_rate_hz = r.positiveDouble("ir_rate_hz", o.ir_rate_hz);
  o.ground_truth_rate_hz = r.positiveDouble("ground_truth_rate_hz", o.ground_truth_rate_hz);
  o.cmd_vel_timeout_s = r.positiveDouble("cmd_vel_timeout_s", o.cmd_vel_timeout_s);
  o.hold_for_consumers = r.optionalBool("hold_for_consumers", o.hold_for_consumers);
  o.max_command_lag_s = r.positiveDouble("max_command_lag_s", o.max_command_lag_s);
  o.max_stamp_lag_s = r.positiveDouble("max_stamp_lag_s", o.max_stamp_lag_s);
  o.consumer_wait_s = r.positiveDouble("consumer_wait_s", o.consumer_wait_s);
  o.world_frame = r.optionalString("world_frame", o.world_frame);
  o.base_frame = r.optionalString("base_frame", o.base_frame);
  o.map_frame = r.optionalString("map_frame", o.map_frame);
  o.publish_world_to_map = r.optionalBool("publish_world_to_map", o.publish_world_to_map);
  r.finish();
  for (const char* key : {"encoder_rate_hz", "ir_rate_hz", "ground_truth_rate_hz"}) {
    if (r.optionalDouble(key, 1.0) * o.step_s > 1.0 + 1e-9) {
      r.fail(key, "at most 1 / step_s = " + std::to_string(1.0 / o.step_s) + " Hz (one message per physics step)",
             std::to_string(r.optionalDouble(key, 1.0)));
    }
  }
  return o;
}

}  // namespace vgn
