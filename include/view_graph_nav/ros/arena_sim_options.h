// The arena_sim node's options (config/arena_sim.yaml).
// Plain struct with unit-suffixed fields, parsed from a YAML mapping (the node's private parameters,
// converted by param_loader.h, or a shipped config file in tests). No ROS include here.
#pragma once

#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

namespace vgn {

struct ArenaSimOptions {
  std::string arena_file;             // required
  std::string robot_file;             // required
  double step_s = 0.01;               // fixed physics step
  double real_time_factor = 1.0;      // 1 = real time, N = N× faster, 0 = as fast as possible
  std::uint64_t seed = 1;
  double encoder_rate_hz = 50.0;
  double ir_rate_hz = 20.0;
  double ground_truth_rate_hz = 50.0;
  double cmd_vel_timeout_s = 0.5;     // the robot stops when no command came for this long (sim time)
  // Consumer pacing (sim/consumer_pacing.h): /clock holds while a driving controller or the snapshot /
  // odom stream lags by more than these (sim time), for at most consumer_wait_s of wall time per episode.
  bool hold_for_consumers = true;
  double max_command_lag_s = 0.15;
  double max_stamp_lag_s = 0.3;
  double consumer_wait_s = 2.0;
  std::string world_frame = "world";
  std::string base_frame = "base_link";
  std::string map_frame = "map";
  bool publish_world_to_map = true;   // static world → map at the start pose, for visualisation only
};

ArenaSimOptions parseArenaSimOptions(const YAML::Node& node, const std::string& source);

}  // namespace vgn
