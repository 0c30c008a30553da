// The spiral_demo node's options (config/spiral_demo.yaml).
// Plain struct with unit-suffixed fields, parsed from a YAML mapping (the node's private parameters,
// converted by param_loader.h, or a shipped config file in tests). No ROS include here.
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

namespace vgn {

struct SpiralDemoOptions {
  double turn_spacing_m = 0.25;    // radial distance between consecutive turns
  double start_radius_m = 0.1;
  double max_radius_m = 1.1;
  double speed_m_per_s = 0.06;
  double lookahead_m = 0.06;
  double record_spacing_m = 0.2;   // a snapshot every this much path length
  double time_limit_s = 1200.0;    // sim time
  std::string output_dir;          // required
  std::string arena_file;          // required (for the figure)
};

SpiralDemoOptions parseSpiralDemoOptions(const YAML::Node& node, const std::string& source);

}  // namespace vgn
