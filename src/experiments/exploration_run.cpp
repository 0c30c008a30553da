#include "view_graph_nav/experiments/exploration_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/experiments/in_process_rig.h"
#include "view_graph_nav/graph/mapper_options.h"

namespace vgn {

void ExplorationRunOptions::validate() const {
  planner.validate();
  homing.validate();
  warping.validate();
  odometry.validate();
  simulation.validate();
  requirePositive("ExplorationRunOptions", "control_rate_hz", control_rate_hz);
  requirePositive("ExplorationRunOptions", "snapshot_rate_hz", snapshot_rate_hz);
  requireNonNegative("ExplorationRunOptions", "settle_s", settle_s);
  requirePositive("ExplorationRunOptions", "max_sim_time_s", max_sim_time_s);
  requirePositive("ExplorationRunOptions", "trajectory_sample_s", trajectory_sample_s);
  if (control_rate_hz * simulation.step_s > 1.0 + 1e-9 || snapshot_rate_hz * simulation.step_s > 1.0 + 1e-9) {
    throw InvalidArgument("ExplorationRunOptions: control_rate_hz and snapshot_rate_hz: expected at most "
                          "1 / simulation.step_s");
  }
}

double safetyNetS(double limit_s, double planner_max_time_s) {
  if (planner_max_time_s <= 0.0) return limit_s;
  return std::max(limit_s, planner_max_time_s + kBudgetOverrunS);
}

ExplorationRunOptions loadExplorationRunOptions(const std::string& config_dir) {
  ExplorationRunOptions o;
  const std::string odometry_file = config_dir + "/odometry.yaml";
  const YAML::Node odometry = loadYamlFile(odometry_file);
  parseMotionModelKeys(YamlReader(odometry, odometry_file), &o.odometry);

  const std::string homing_file = config_dir + "/homing.yaml";
  YAML::Node homing = loadYamlFile(homing_file);
  homing["motion_model"] = odometry;  // as the launch files load it
  const HomingControllerOptions h = parseHomingControllerOptions(YamlReader(homing, homing_file));
  o.homing = h.homing;
  o.method = h.method;
  o.warping = h.warping;
  o.control_rate_hz = h.control_rate_hz;

  const std::string explorer_file = config_dir + "/explorer.yaml";
  const YAML::Node explorer = loadYamlFile(explorer_file);
  const YamlReader top(explorer, explorer_file);
  o.planner = parseExplorationOptions(top.child("planner"));
  o.planner.relative_integrator = o.odometry;

  // graph_mapper.yaml holds node keys (frames, rates) as well; its parser in the ROS layer checks them.
  const std::string mapper_file = config_dir + "/graph_mapper.yaml";
  const YamlReader m(loadYamlFile(mapper_file), mapper_file);
  parseMapperSolverKeys(m, &o.mapper);
  return o;
}

ExplorationRecord runExploration(const Arena& arena, const RobotDescription& robot, const Pose2& start,
                                 const ExplorationRunOptions& options, std::uint64_t seed) {
  options.validate();
  const auto wall_start = std::chrono::steady_clock::now();
  Random rng(seed);
  InProcessRig rig(arena, robot, options, &rng);
  std::string why;
  if (!rig.sim.setPose(start, &why)) {
    throw InvalidArgument("runExploration: start pose (" + formatNumber(start.x) + ", " + formatNumber(start.y) +
                          ") is not free: " + why);
  }
  Simulation& sim = rig.sim;
  GraphMapper& mapper = rig.mapper;
  ExplorationPlanner planner(options.planner, &rig.client, rng.childSeed());
  planner.setIrBearings(irBearings(robot.ir));

  ExplorationRecord record;
  record.arena = arena;
  record.seed = seed;
  record.world_from_map = sim.pose();
  const long max_steps =
      std::lround(safetyNetS(options.max_sim_time_s, options.planner.max_time_s) / rig.sim_options.step_s);
  // The uncalibrated estimate: the same encoder stream integrated by a second odometry that is never
  // corrected (the odometry node's own output; map → odom is what recalibration changes).
  ExecutorHooks hooks;
  hooks.sample = [&](double t) {
    record.trajectory_truth.push_back({t, sim.pose()});
    record.trajectory_estimated.push_back({t, compose(mapper.mapFromOdom(), rig.odometry.pose())});
    record.trajectory_uncalibrated.push_back({t, rig.odometry.pose()});
  };
  // One line per event; a detail's commas become semicolons so that every line has five fields.
  auto addEvent = [&](double t, const std::string& what, ExplorationStep step, NodeId node, std::string detail) {
    std::replace(detail.begin(), detail.end(), ',', ';');
    record.events.push_back(formatNumber(t) + "," + what + "," + toString(step) + "," + std::to_string(node) + "," +
                            detail);
  };
  ExplorationRequest last_home;  // the trial a "refused" line names
  hooks.event = [&](double t, const std::string& what, const ExplorationRequest& request, const std::string& detail) {
    const NodeId node = what == "move_result" ? planner.status().current_node : request.node;
    if (what == "home_result") last_home = request;
    addEvent(t, what, request.step, node, detail);
  };
  int refused = 0;
  long anchorings = mapper.anchorings();
  auto markAnchoring = [&]() {
    record.anchorings.push_back({sim.time_s(), rig.odometry.pose().theta, sim.pose().theta});
  };
  hooks.after_decision = [&]() {
    // A homing success the planner refused (implausible_recalibrations): why, on a line of its own.
    if (planner.status().implausible_recalibrations != refused) {
      refused = planner.status().implausible_recalibrations;
      addEvent(sim.time_s(), "refused", last_home.step, last_home.node, planner.status().last_error);
    }
    while (static_cast<int>(record.node_truth.size()) < mapper.graph().nodeCount()) {
      record.node_truth.push_back(sim.pose());
    }
    if (mapper.anchorings() != anchorings) {
      anchorings = mapper.anchorings();
      markAnchoring();
    }
  };

  planner.start(sim.time_s(), rig.odometry.pose(), rig.odometry.covariance());
  markAnchoring();  // the map frame is the start pose
  anchorings = mapper.anchorings();
  hooks.sample(sim.time_s());
  const bool done = executeRequests(rig, planner, max_steps, hooks, &record.distance_m);
  hooks.sample(sim.time_s());
  record.graph = mapper.graph();
  record.status = planner.status();
  if (!done) {
    record.status.finished = true;
    record.status.end_reason = "sim_time_limit";
  }
  record.sim_time_s = sim.time_s();
  record.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return record;
}

}  // namespace vgn
