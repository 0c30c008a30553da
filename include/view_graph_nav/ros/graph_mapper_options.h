// The graph_mapper node's options (config/graph_mapper.yaml).
// Plain struct with unit-suffixed fields, parsed from a YAML mapping (the node's private parameters,
// converted by param_loader.h, or a shipped config file in tests). No ROS include here.
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "view_graph_nav/graph/graph_mapper.h"

namespace vgn {

struct GraphMapperNodeOptions {
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  double tf_rate_hz = 20.0;          // map → odom publication rate
  double tf_future_s = 0.1;          // stamp the correction this far ahead (tf lookups just after it)
  // Relaxation and batch keys (graph/mapper_options.h: move_threshold_m, max_node_updates, relaxation,
  // loop_closure_hops, ..., max_iterations), shared with the in-process runs.
  GraphMapperOptions solver;
  double node_marker_size_m = 0.03;
  std::string graph_file;            // loaded at start-up when not empty (as load_graph; a refused file ends the node)
  // Crash-safe persistence (graph/mapper_journal.h): every accepted operation is appended to this file
  // and synced before the answer; empty = none.
  std::string journal;
  bool autoload = true;              // on start, replay the journal (a respawned mapper has its graph back)
  int snapshot_pixels = 72;          // the camera's pixel count (robot.yaml camera.pixels); add_node refuses others
};

GraphMapperNodeOptions parseGraphMapperNodeOptions(const YAML::Node& node, const std::string& source);

}  // namespace vgn
