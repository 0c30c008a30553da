// The panorama_renderer node's options (config/panorama_renderer.yaml).
// Plain struct with unit-suffixed fields, parsed from a YAML mapping (the node's private parameters,
// converted by param_loader.h, or a shipped config file in tests). No ROS include here.
#pragma once

#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

namespace vgn {

struct PanoramaRendererOptions {
  std::string arena_file;  // required
  std::string robot_file;  // required (camera section)
  double rate_hz = 10.0;   // in sim time
  std::uint64_t seed = 2;
  int image_rows = 8;      // rows of the mono8 image for rviz (the snapshot row repeated)
  std::string frame_id = "base_link";
};

PanoramaRendererOptions parsePanoramaRendererOptions(const YAML::Node& node, const std::string& source);

}  // namespace vgn
