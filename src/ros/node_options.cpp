#include "view_graph_nav/ros/node_options.h"

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/yaml_params.h"

namespace vgn {

namespace {

std::uint64_t parseSeed(const YamlReader& r, std::uint64_t fallback) {
  const int seed = r.optionalInt("seed", static_cast<int>(fallback));
  if (seed < 0) r.fail("seed", "an integer >= 0", std::to_string(seed));
  return static_cast<std::uint64_t>(seed);
}

// Keys every node may carry but does not read itself (set by roslaunch or shared launch args).
const std::set<std::string> kIgnored = {"use_sim_time"};

std::set<std::string> withIgnored(std::set<std::string> keys) {
  keys.insert(kIgnored.begin(), kIgnored.end());
  return keys;
}

// The motion-model keys shared by the odometry node's YAML and the sections loaded from it.
void parseMotionModel(const YamlReader& r, PathIntegratorOptions* integrator) {
  OdometryMotionModel& m = integrator->model;
  m.alpha1 = r.nonNegativeDouble("alpha1", m.alpha1);
  m.alpha2 = r.nonNegativeDouble("alpha2", m.alpha2);
  m.alpha3 = r.nonNegativeDouble("alpha3", m.alpha3);
  m.alpha4 = r.nonNegativeDouble("alpha4", m.alpha4);
  integrator->segment_length_m = r.positiveDouble("segment_length_m", integrator->segment_length_m);
  integrator->segment_angle_rad =
      degToRad(r.positiveDouble("segment_angle_deg", radToDeg(integrator->segment_angle_rad)));
}

}  // namespace

ArenaSimOptions parseArenaSimOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  r.rejectUnknownKeys(withIgnored({"arena_file", "robot_file", "step_s", "real_time_factor", "seed",
                                   "encoder_rate_hz", "ir_rate_hz", "ground_truth_rate_hz", "cmd_vel_timeout_s",
                                   "world_frame", "base_frame", "map_frame", "publish_world_to_map"}));
  ArenaSimOptions o;
  o.arena_file = r.requiredString("arena_file");
  o.robot_file = r.requiredString("robot_file");
  o.step_s = r.positiveDouble("step_s", o.step_s);
  o.real_time_factor = r.nonNegativeDouble("real_time_factor", o.real_time_factor);
  o.seed = parseSeed(r, o.seed);
  o.encoder_rate_hz = r.positiveDouble("encoder_rate_hz", o.encoder_rate_hz);
  o.ir_rate_hz = r.positiveDouble("ir_rate_hz", o.ir_rate_hz);
  o.ground_truth_rate_hz = r.positiveDouble("ground_truth_rate_hz", o.ground_truth_rate_hz);
  o.cmd_vel_timeout_s = r.positiveDouble("cmd_vel_timeout_s", o.cmd_vel_timeout_s);
  o.world_frame = r.optionalString("world_frame", o.world_frame);
  o.base_frame = r.optionalString("base_frame", o.base_frame);
  o.map_frame = r.optionalString("map_frame", o.map_frame);
  o.publish_world_to_map = r.optionalBool("publish_world_to_map", o.publish_world_to_map);
  for (const char* key : {"encoder_rate_hz", "ir_rate_hz", "ground_truth_rate_hz"}) {
    if (r.optionalDouble(key, 1.0) * o.step_s > 1.0 + 1e-9) {
      r.fail(key, "at most 1 / step_s = " + std::to_string(1.0 / o.step_s) + " Hz (one message per physics step)",
             std::to_string(r.optionalDouble(key, 1.0)));
    }
  }
  return o;
}

PanoramaRendererOptions parsePanoramaRendererOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  r.rejectUnknownKeys(withIgnored({"arena_file", "robot_file", "rate_hz", "seed", "image_rows", "frame_id"}));
  PanoramaRendererOptions o;
  o.arena_file = r.requiredString("arena_file");
  o.robot_file = r.requiredString("robot_file");
  o.rate_hz = r.positiveDouble("rate_hz", o.rate_hz);
  o.seed = parseSeed(r, o.seed);
  o.image_rows = r.positiveInt("image_rows", o.image_rows);
  o.frame_id = r.optionalString("frame_id", o.frame_id);
  return o;
}

OdometryOptions parseOdometryOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  r.rejectUnknownKeys(withIgnored({"robot_file", "alpha1", "alpha2", "alpha3", "alpha4", "segment_length_m",
                                   "segment_angle_deg", "odom_frame", "base_frame", "publish_tf",
                                   "max_plausible_wheel_speed_m_per_s"}));
  OdometryOptions o;
  o.robot_file = r.requiredString("robot_file");
  parseMotionModel(r, &o.integrator);
  o.odom_frame = r.optionalString("odom_frame", o.odom_frame);
  o.base_frame = r.optionalString("base_frame", o.base_frame);
  o.publish_tf = r.optionalBool("publish_tf", o.publish_tf);
  o.max_plausible_wheel_speed_m_per_s =
      r.positiveDouble("max_plausible_wheel_speed_m_per_s", o.max_plausible_wheel_speed_m_per_s);
  return o;
}

SpiralDemoOptions parseSpiralDemoOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  r.rejectUnknownKeys(withIgnored({"turn_spacing_m", "start_radius_m", "max_radius_m", "speed_m_per_s",
                                   "lookahead_m", "record_spacing_m", "time_limit_s", "output_dir", "arena_file"}));
  SpiralDemoOptions o;
  o.turn_spacing_m = r.positiveDouble("turn_spacing_m", o.turn_spacing_m);
  o.start_radius_m = r.positiveDouble("start_radius_m", o.start_radius_m);
  o.max_radius_m = r.positiveDouble("max_radius_m", o.max_radius_m);
  o.speed_m_per_s = r.positiveDouble("speed_m_per_s", o.speed_m_per_s);
  o.lookahead_m = r.positiveDouble("lookahead_m", o.lookahead_m);
  o.record_spacing_m = r.positiveDouble("record_spacing_m", o.record_spacing_m);
  o.time_limit_s = r.positiveDouble("time_limit_s", o.time_limit_s);
  o.output_dir = r.requiredString("output_dir");
  o.arena_file = r.requiredString("arena_file");
  if (o.max_radius_m <= o.start_radius_m) {
    r.fail("max_radius_m", "a radius larger than start_radius_m (" + std::to_string(o.start_radius_m) + ")",
           std::to_string(o.max_radius_m));
  }
  return o;
}

}  // namespace vgn

namespace vgn {

GraphMapperNodeOptions parseGraphMapperNodeOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  r.rejectUnknownKeys(withIgnored({"map_frame", "odom_frame", "tf_rate_hz", "tf_future_s", "move_threshold_m",
                                   "total_move_threshold_m", "max_node_updates", "max_iterations",
                                   "node_marker_size_m"}));
  GraphMapperNodeOptions o;
  o.map_frame = r.optionalString("map_frame", o.map_frame);
  o.odom_frame = r.optionalString("odom_frame", o.odom_frame);
  o.tf_rate_hz = r.positiveDouble("tf_rate_hz", o.tf_rate_hz);
  o.tf_future_s = r.nonNegativeDouble("tf_future_s", o.tf_future_s);
  o.move_threshold_m = r.positiveDouble("move_threshold_m", o.move_threshold_m);
  o.total_move_threshold_m = r.positiveDouble("total_move_threshold_m", o.total_move_threshold_m);
  o.max_node_updates = r.positiveInt("max_node_updates", o.max_node_updates);
  o.max_iterations = r.positiveInt("max_iterations", o.max_iterations);
  o.node_marker_size_m = r.positiveDouble("node_marker_size_m", o.node_marker_size_m);
  return o;
}

}  // namespace vgn

namespace vgn {

HomingNodeOptions parseHomingNodeOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  r.rejectUnknownKeys(withIgnored({"robot_file", "method", "seed", "control_rate_hz", "get_graph_service", "warping",
                                   "homing", "move", "avoidance", "motion_model"}));
  HomingNodeOptions o;
  o.robot_file = r.requiredString("robot_file");
  o.method = r.optionalString("method", o.method);
  if (o.method != "warping" && o.method != "min-warping") r.fail("method", "warping or min-warping", "'" + o.method + "'");
  o.seed = parseSeed(r, o.seed);
  o.control_rate_hz = r.positiveDouble("control_rate_hz", o.control_rate_hz);
  o.get_graph_service = r.optionalString("get_graph_service", o.get_graph_service);
  if (r.has("warping")) {
    const YamlReader w = r.child("warping");
    w.rejectUnknownKeys({"alpha_steps", "psi_steps", "rho_steps", "rho_max", "blur_sigma_px"});
    o.warping.alpha_steps = w.positiveInt("alpha_steps", o.warping.alpha_steps);
    o.warping.psi_steps = w.positiveInt("psi_steps", o.warping.psi_steps);
    o.warping.rho_steps = w.positiveInt("rho_steps", o.warping.rho_steps);
    o.warping.rho_max = w.unitDouble("rho_max", o.warping.rho_max);
    o.warping.blur_sigma_px = w.nonNegativeDouble("blur_sigma_px", o.warping.blur_sigma_px);
  }
  CombinedHomingOptions& h = o.homing;
  if (r.has("homing")) {
    const YamlReader c = r.child("homing");
    c.rejectUnknownKeys({"landmark_distance_m", "step_gain", "max_step_m", "success_distance_ratio",
                         "success_iterations", "max_iterations", "max_avoidance_episodes", "settle_s",
                         "snapshot_timeout_s"});
    h.landmark_distance_m = c.positiveDouble("landmark_distance_m", h.landmark_distance_m);
    h.step_gain = c.positiveDouble("step_gain", h.step_gain);
    h.max_step_m = c.positiveDouble("max_step_m", h.max_step_m);
    h.success_distance_ratio = c.unitDouble("success_distance_ratio", h.success_distance_ratio);
    h.success_iterations = c.positiveInt("success_iterations", h.success_iterations);
    h.max_iterations = c.positiveInt("max_iterations", h.max_iterations);
    h.max_avoidance_episodes = c.positiveInt("max_avoidance_episodes", h.max_avoidance_episodes);
    h.settle_s = c.nonNegativeDouble("settle_s", h.settle_s);
    h.snapshot_timeout_s = c.positiveDouble("snapshot_timeout_s", h.snapshot_timeout_s);
  }
  if (r.has("move")) {
    const YamlReader m = r.child("move");
    m.rejectUnknownKeys({"drive_speed_m_per_s", "max_turn_speed_rad_per_s", "obstacle_threshold"});
    h.move.drive_speed_m_per_s = m.positiveDouble("drive_speed_m_per_s", h.move.drive_speed_m_per_s);
    h.move.max_turn_speed_rad_per_s = m.positiveDouble("max_turn_speed_rad_per_s", h.move.max_turn_speed_rad_per_s);
    h.move.obstacle_threshold = m.positiveDouble("obstacle_threshold", h.move.obstacle_threshold);
  }
  if (r.has("avoidance")) {
    const YamlReader a = r.child("avoidance");
    a.rejectUnknownKeys({"trigger_threshold", "clear_threshold"});
    h.avoidance.trigger_threshold = a.positiveDouble("trigger_threshold", h.avoidance.trigger_threshold);
    h.avoidance.clear_threshold = a.positiveDouble("clear_threshold", h.avoidance.clear_threshold);
  }
  if (r.has("motion_model")) parseMotionModel(r.child("motion_model"), &h.relative_integrator);
  try {
    o.warping.validate();
    h.validate();
  } catch (const InvalidArgument& e) {
    throw ConfigError(source + ": " + e.what());
  }
  return o;
}

}  // namespace vgn

namespace vgn {

ReconstructionDriverOptions parseReconstructionDriverOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  r.rejectUnknownKeys(withIgnored({"arena_file", "robot_file", "output_dir", "seed", "settle_s", "move_timeout_s",
                                   "start_radius_m", "turn_spacing_m", "max_radius_m", "node_spacing_m",
                                   "odometry_noise_fraction", "landmark_radius_m", "max_link_distance_m",
                                   "motion_model"}));
  ReconstructionDriverOptions o;
  o.arena_file = r.requiredString("arena_file");
  o.robot_file = r.requiredString("robot_file");
  o.output_dir = r.requiredString("output_dir");
  o.seed = parseSeed(r, o.seed);
  o.settle_s = r.nonNegativeDouble("settle_s", o.settle_s);
  o.move_timeout_s = r.positiveDouble("move_timeout_s", o.move_timeout_s);
  ReconstructionOptions& e = o.experiment;
  e.start_radius_m = r.positiveDouble("start_radius_m", e.start_radius_m);
  e.turn_spacing_m = r.positiveDouble("turn_spacing_m", e.turn_spacing_m);
  e.max_radius_m = r.positiveDouble("max_radius_m", e.max_radius_m);
  e.node_spacing_m = r.positiveDouble("node_spacing_m", e.node_spacing_m);
  e.odometry_noise_fraction = r.nonNegativeDouble("odometry_noise_fraction", e.odometry_noise_fraction);
  e.landmark_radius_m = r.positiveDouble("landmark_radius_m", e.landmark_radius_m);
  e.max_link_distance_m = r.positiveDouble("max_link_distance_m", e.max_link_distance_m);
  if (r.has("motion_model")) parseMotionModel(r.child("motion_model"), &e.integrator);
  try {
    e.validate();
  } catch (const InvalidArgument& ex) {
    throw ConfigError(source + ": " + ex.what());
  }
  return o;
}

}  // namespace vgn

namespace vgn {

ExplorerNodeOptions parseExplorerNodeOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  r.rejectUnknownKeys(withIgnored({"planner", "motion_model", "seed", "settle_s", "move_timeout_s", "home_timeout_s",
                                   "snapshot_timeout_s", "service_wait_s", "state_rate_hz", "coverage_radius_m",
                                   "coverage_cell_m", "map_frame", "add_node_service", "add_relation_service",
                                   "mark_edge_service", "get_graph_service", "localize_service",
                                   "recalibrate_service"}));
  ExplorerNodeOptions o;
  if (r.has("planner")) o.planner = parseExplorationOptions(r.child("planner"));
  if (r.has("motion_model")) parseMotionModel(r.child("motion_model"), &o.planner.relative_integrator);
  o.seed = parseSeed(r, o.seed);
  o.settle_s = r.nonNegativeDouble("settle_s", o.settle_s);
  o.move_timeout_s = r.positiveDouble("move_timeout_s", o.move_timeout_s);
  o.home_timeout_s = r.positiveDouble("home_timeout_s", o.home_timeout_s);
  o.snapshot_timeout_s = r.positiveDouble("snapshot_timeout_s", o.snapshot_timeout_s);
  o.service_wait_s = r.positiveDouble("service_wait_s", o.service_wait_s);
  o.state_rate_hz = r.positiveDouble("state_rate_hz", o.state_rate_hz);
  o.coverage_radius_m = r.positiveDouble("coverage_radius_m", o.coverage_radius_m);
  o.coverage_cell_m = r.positiveDouble("coverage_cell_m", o.coverage_cell_m);
  o.map_frame = r.optionalString("map_frame", o.map_frame);
  o.add_node_service = r.optionalString("add_node_service", o.add_node_service);
  o.add_relation_service = r.optionalString("add_relation_service", o.add_relation_service);
  o.mark_edge_service = r.optionalString("mark_edge_service", o.mark_edge_service);
  o.get_graph_service = r.optionalString("get_graph_service", o.get_graph_service);
  o.localize_service = r.optionalString("localize_service", o.localize_service);
  o.recalibrate_service = r.optionalString("recalibrate_service", o.recalibrate_service);
  if (o.coverage_cell_m > o.coverage_radius_m) {
    r.fail("coverage_cell_m", "at most coverage_radius_m (" + std::to_string(o.coverage_radius_m) + ")",
           std::to_string(o.coverage_cell_m));
  }
  try {
    o.planner.validate();
  } catch (const InvalidArgument& e) {
    throw ConfigError(source + ": planner: " + e.what());
  }
  return o;
}

ExplorationClientOptions parseExplorationClientOptions(const YAML::Node& node, const std::string& source) {
  const YamlReader r(node, source);
  r.rejectUnknownKeys(withIgnored({"arena_file", "robot_file", "output_dir", "max_nodes", "max_time_s", "seed",
                                   "sim_time_limit_s", "trajectory_sample_s", "server_wait_s", "save_graph_service",
                                   "map_frame", "odom_frame"}));
  ExplorationClientOptions o;
  o.arena_file = r.requiredString("arena_file");
  o.robot_file = r.requiredString("robot_file");
  o.output_dir = r.requiredString("output_dir");
  o.max_nodes = r.optionalInt("max_nodes", o.max_nodes);
  if (o.max_nodes < 0) r.fail("max_nodes", "an integer >= 0 (0 = no budget)", std::to_string(o.max_nodes));
  o.max_time_s = r.nonNegativeDouble("max_time_s", o.max_time_s);
  o.seed = parseSeed(r, o.seed);
  o.sim_time_limit_s = r.positiveDouble("sim_time_limit_s", o.sim_time_limit_s);
  o.trajectory_sample_s = r.positiveDouble("trajectory_sample_s", o.trajectory_sample_s);
  o.server_wait_s = r.positiveDouble("server_wait_s", o.server_wait_s);
  o.save_graph_service = r.optionalString("save_graph_service", o.save_graph_service);
  o.map_frame = r.optionalString("map_frame", o.map_frame);
  o.odom_frame = r.optionalString("odom_frame", o.odom_frame);
  return o;
}

}  // namespace vgn
