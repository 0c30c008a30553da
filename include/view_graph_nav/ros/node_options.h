// Options of each node as plain structs with unit-suffixed fields, parsed from a YAML mapping (the
// node's private parameters, converted by param_loader.h, or a shipped config/*.yaml file in tests).
// No ROS include here: the parsers are unit-tested without a roscore.
#pragma once

#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

#include "view_graph_nav/motion/path_integrator.h"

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
  std::string world_frame = "world";
  std::string base_frame = "base_link";
  std::string map_frame = "map";
  bool publish_world_to_map = true;   // static world → map at the start pose, for visualisation only
};

struct PanoramaRendererOptions {
  std::string arena_file;  // required
  std::string robot_file;  // required (camera section)
  double rate_hz = 10.0;   // in sim time
  std::uint64_t seed = 2;
  int image_rows = 8;      // rows of the mono8 image for rviz (the snapshot row repeated)
  std::string frame_id = "base_link";
};

struct OdometryOptions {
  std::string robot_file;  // required (wheel base, ticks per metre)
  PathIntegratorOptions integrator;
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  bool publish_tf = true;
  // An encoder message implying a wheel speed above this is refused as corrupt.
  double max_plausible_wheel_speed_m_per_s = 1.0;
};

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

ArenaSimOptions parseArenaSimOptions(const YAML::Node& node, const std::string& source);
PanoramaRendererOptions parsePanoramaRendererOptions(const YAML::Node& node, const std::string& source);
OdometryOptions parseOdometryOptions(const YAML::Node& node, const std::string& source);
SpiralDemoOptions parseSpiralDemoOptions(const YAML::Node& node, const std::string& source);

}  // namespace vgn

namespace vgn {

struct GraphMapperNodeOptions {
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  double tf_rate_hz = 20.0;          // map → odom publication rate
  double tf_future_s = 0.1;          // stamp the correction this far ahead (tf lookups just after it)
  double move_threshold_m = 1e-4;    // relaxation: a node moving more queues its neighbours
  double total_move_threshold_m = 1e-5;
  int max_node_updates = 200;        // relaxation cap per measurement
  int max_iterations = 200;          // batch solver iterations
  double node_marker_size_m = 0.03;
};

GraphMapperNodeOptions parseGraphMapperNodeOptions(const YAML::Node& node, const std::string& source);

}  // namespace vgn

#include "view_graph_nav/motion/combined_homing.h"

namespace vgn {

struct HomingNodeOptions {
  std::string robot_file;            // required (IR layout, camera pixel count)
  std::string method = "warping";    // "warping" or "min-warping"
  WarpingOptions warping;
  CombinedHomingOptions homing;      // homing.relative_integrator from the motion_model section
  double control_rate_hz = 20.0;     // sim time
  std::uint64_t seed = 3;            // obstacle avoidance's random durations
  std::string get_graph_service = "get_graph";  // for goals given as a node id
};

// Keys: robot_file, method, seed, control_rate_hz, get_graph_service,
// warping: {alpha_steps, psi_steps, rho_steps, rho_max, blur_sigma_px},
// homing: {landmark_distance_m, step_gain, max_step_m, success_distance_ratio, success_iterations,
//          max_iterations, max_avoidance_episodes, settle_s, snapshot_timeout_s},
// move: {drive_speed_m_per_s, max_turn_speed_rad_per_s, obstacle_threshold},
// avoidance: {trigger_threshold, clear_threshold},
// motion_model: {alpha1..alpha4, segment_length_m, segment_angle_deg} (other keys there are ignored, so
// the odometry node's YAML can be loaded into it).
HomingNodeOptions parseHomingNodeOptions(const YAML::Node& node, const std::string& source);

}  // namespace vgn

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

#include "view_graph_nav/exploration/exploration_planner.h"

namespace vgn {

struct ExplorerNodeOptions {
  ExplorationOptions planner;        // planner.relative_integrator from the motion_model section
  std::uint64_t seed = 4;            // the planner's random exploration steps
  double settle_s = 0.3;             // after a move or homing trial, before the view counts (sim time)
  double move_timeout_s = 120.0;     // sim time per move goal (then cancelled: a failed move)
  double home_timeout_s = 600.0;     // sim time per home goal (then cancelled: a failed trial)
  double snapshot_timeout_s = 10.0;  // sim time to wait for a settled snapshot before the goal ends
  double service_wait_s = 2.0;       // wall time a mapper call waits for a service not advertised yet
  double state_rate_hz = 2.0;        // feedback, ~state, route and ~focus_region while a request runs
  double coverage_radius_m = 0.25;   // feedback coverage_estimate_m2: area within this of the nodes
  double coverage_cell_m = 0.02;
  std::string map_frame = "map";
  std::string add_node_service = "add_node";
  std::string add_relation_service = "add_relation";
  std::string mark_edge_service = "mark_edge";
  std::string get_graph_service = "get_graph";
  std::string localize_service = "localize";
  std::string recalibrate_service = "recalibrate";
};

// Keys: the fields above (seed, settle_s, …, *_service), planner: {the keys of parseExplorationOptions},
// motion_model: {alpha1..alpha4, segment_length_m, segment_angle_deg} (other keys there are ignored, so
// the odometry node's YAML can be loaded into it). Throws ConfigError naming the first offending key.
ExplorerNodeOptions parseExplorerNodeOptions(const YAML::Node& node, const std::string& source);

struct ExplorationClientOptions {
  std::string arena_file;            // required (coverage, figures)
  std::string robot_file;            // required (the robot radius of the coverage grid)
  std::string output_dir;            // required
  int max_nodes = 0;                 // the explore goal's budgets (0 = none)
  double max_time_s = 0.0;
  std::uint64_t seed = 1;            // recorded in the result folder
  double sim_time_limit_s = 20000.0; // safety net: cancel the goal and write what there is
  double trajectory_sample_s = 0.5;  // sim time between trajectory samples
  double server_wait_s = 120.0;      // wall time to wait for the explore action and save_graph
  std::string save_graph_service = "save_graph";
  std::string map_frame = "map";
  std::string odom_frame = "odom";
};

// Keys: the fields above. Throws ConfigError naming the first offending key.
ExplorationClientOptions parseExplorationClientOptions(const YAML::Node& node, const std::string& source);

}  // namespace vgn
