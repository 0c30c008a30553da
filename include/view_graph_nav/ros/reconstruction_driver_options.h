// The reconstruction_driver node's options (config/reconstruction_driver.yaml): the in-process
// experiment's (experiments/trajectory_reconstruction.h) and the node's own.
// Plain struct with unit-suffixed fields, parsed from a YAML mapping (the node's private parameters,
// converted by param_loader.h, or a shipped config file in tests). No ROS include here.
#pragma once

#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

#include "view_graph_nav/experiments/trajectory_reconstruction.h"

namespace vgn {

struct ReconstructionDriverOptions {
  std::string arena_file;   // required (the figure, the record)
  std::string robot_file;   // required (camera pixels)
  std::string output_dir;   // required
  ReconstructionOptions experiment;  // spiral, node spacing, noise, vision (the in-process defaults)
  std::uint64_t seed = 1;            // the added odometry noise
  double settle_s = 0.3;             // after a move, before the node's snapshot counts (sim time)
  double move_timeout_s = 120.0;     // sim time per move goal
};

// Keys: arena_file, robot_file, output_dir, seed, settle_s, move_timeout_s, start_radius_m, turn_spacing_m,
// max_radius_m, node_spacing_m, odometry_noise_fraction, landmark_radius_m, max_link_distance_m,
// motion_model: {alpha1..alpha4, segment_length_m, segment_angle_deg} (other keys there are ignored).
ReconstructionDriverOptions parseReconstructionDriverOptions(const YAML::Node& node, const std::string& source);

}  // namespace vgn
