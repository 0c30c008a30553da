// The homing node's options (config/homing.yaml): the homing controller's (motion/combined_homing.h)
// and the node's own.
// Plain struct with unit-suffixed fields, parsed from a YAML mapping (the node's private parameters,
// converted by param_loader.h, or a shipped config file in tests). No ROS include here.
#pragma once

#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

#include "view_graph_nav/motion/combined_homing.h"

namespace vgn {

struct HomingNodeOptions {
  std::string robot_file;            // required (IR layout, camera pixel count)
  HomingControllerOptions controller;  // method, warping, combined homing, control rate
  std::uint64_t seed = 3;            // obstacle avoidance's random durations
  std::string get_graph_service = "get_graph";  // for goals given as a node id
};

// Keys: robot_file, seed, get_graph_service and those of parseHomingControllerOptions: method,
// control_rate_hz, warping: {…}, homing: {…}, move: {…}, avoidance: {…}, motion_model: {…}.
HomingNodeOptions parseHomingNodeOptions(const YAML::Node& node, const std::string& source);

}  // namespace vgn
