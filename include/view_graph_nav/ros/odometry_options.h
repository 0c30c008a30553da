// The odometry node's options (config/odometry.yaml); the motion model is the path integrator's.
// Plain struct with unit-suffixed fields, parsed from a YAML mapping (the node's private parameters,
// converted by param_loader.h, or a shipped config file in tests). No ROS include here.
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "view_graph_nav/motion/path_integrator.h"

namespace vgn {

struct OdometryOptions {
  std::string robot_file;  // required (wheel base, ticks per metre)
  PathIntegratorOptions integrator;
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  bool publish_tf = true;
  // An encoder message implying a wheel speed above this is refused as corrupt.
  double max_plausible_wheel_speed_m_per_s = 1.0;
};

OdometryOptions parseOdometryOptions(const YAML::Node& node, const std::string& source);

}  // namespace vgn
