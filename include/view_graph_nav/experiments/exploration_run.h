// Autonomous exploration in process (§4, §5.2, Figs 8–10a): the simulated robot (Box2D world, encoders,
// IR), the panorama renderer at the true pose, wheel odometry, the polar move and the combined homing
// controller (Fig. 2), the mapper with relaxation, and the exploration planner, wired as the ROS nodes
// wire them and stepped on one clock, as fast as the machine allows. Same options and seed → the same
// run, bit for bit (the saved graph file is byte-identical).
//
// Frames: `world` is the arena's; odometry and the map start at the robot's start pose (map → odom is
// the identity until the first recalibration moves it), so world = start ⊕ map for the evaluation.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/exploration/exploration_planner.h"
#include "view_graph_nav/experiments/trajectory_io.h"
#include "view_graph_nav/graph/graph_mapper.h"
#include "view_graph_nav/graph/view_graph.h"
#include "view_graph_nav/motion/combined_homing.h"
#include "view_graph_nav/motion/path_integrator.h"
#include "view_graph_nav/motion/polar_move.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/sim/simulation.h"
#include "view_graph_nav/vision/warping.h"

namespace vgn {

struct ExplorationRunOptions {
  ExplorationOptions planner;
  CombinedHomingOptions homing;    // the homing node's (config/homing.yaml); its `move` runs the moves
  std::string method = "warping";  // or "min-warping"
  WarpingOptions warping;
  PathIntegratorOptions odometry;  // the odometry node's motion model (config/odometry.yaml)
  GraphMapperOptions mapper;
  SimulationOptions simulation;    // its seed is replaced by one drawn from the run's seed
  double control_rate_hz = 20.0;
  double snapshot_rate_hz = 10.0;
  double settle_s = 0.3;           // after a move or trial, before the view counts as taken at rest
  bool image_noise = true;
  double max_sim_time_s = 50000.0; // safety net beyond the planner's own budgets
  double trajectory_sample_s = 0.5;

  // Throws InvalidArgument naming the first offending field.
  void validate() const;
};

// The sim time at which a run is stopped from outside (in process: max_sim_time_s; the exploration
// client: its sim_time_limit_s): the limit, but never before a planner budget max_time_s has had room to
// end the run itself (the planner checks its budget between steps, so a step may run past it). A run
// that ends at its budget reads `time_budget`, one stopped by the safety net `sim_time_limit`.
constexpr double kBudgetOverrunS = 600.0;
double safetyNetS(double limit_s, double planner_max_time_s);

// The run's options from a config folder of the shipped node configs, so that the in-process run
// behaves like the nodes: explorer.yaml (section `planner`), homing.yaml (the homing controller and its
// move), odometry.yaml (the odometry node's and the planner's relative integrator) and graph_mapper.yaml
// (relaxation and batch settings). Throws ConfigError naming the file and the key.
ExplorationRunOptions loadExplorationRunOptions(const std::string& config_dir);

// An instant at which map → odom was re-anchored at a node (a node recorded, a recalibration), with the
// odometry's heading (odom frame) and the true heading (world frame) then.
struct AnchoringMark {
  double t_s = 0.0;
  double odometry_theta_rad = 0.0;
  double true_theta_rad = 0.0;
};

// One exploration run: what the robot estimated, and the truth for the evaluation.
struct ExplorationRecord {
  Arena arena;
  std::uint64_t seed = 0;
  Pose2 world_from_map;                        // the start pose
  ViewGraph graph;                             // the mapper's final graph (map frame)
  std::vector<Pose2> node_truth;               // true recording pose of each node (world frame), by id
  std::vector<StampedPose> trajectory_truth;   // world frame
  std::vector<StampedPose> trajectory_estimated;     // map → odom ⊕ odometry (map frame)
  std::vector<StampedPose> trajectory_uncalibrated;  // odometry alone (odom frame = map frame at start)
  std::vector<AnchoringMark> anchorings;       // in time order; the first is the start
  ExplorationStatus status;
  // One line per request and per outcome: "t_s,event,step,node,detail" (events.csv).
  std::vector<std::string> events;
  double distance_m = 0.0;   // true path length
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
};

// Runs until the planner finishes (or max_sim_time_s). Throws InvalidArgument on invalid options or a
// start pose that is not free.
ExplorationRecord runExploration(const Arena& arena, const RobotDescription& robot, const Pose2& start,
                                 const ExplorationRunOptions& options, std::uint64_t seed);

// The evaluation of a record (the keys of summary.yaml).
struct ExplorationSummary {
  int nodes = 0;
  int edges = 0;
  int dead_ends = 0;
  int loop_closures = 0;
  int homing_trials = 0;
  int homing_successes = 0;
  double mean_degree = 0.0;
  double coverage = 0.0;  // share of the reachable free area within 25 cm of a node's true position
  double node_rmse_rigid_cm = 0.0;
  double node_scale = 1.0;
  double heading_error_max_deg = 0.0;
  double heading_error_p95_deg = 0.0;
  // The odometry's heading drift since the last anchoring (record.anchorings): the heading error that
  // would remain if every recalibration and every recorded node had the true heading — the floor of
  // heading_error_* for a path integrator corrected at nodes only. 0 without anchorings.
  double heading_drift_max_deg = 0.0;
  double heading_drift_p95_deg = 0.0;
  double trajectory_error_p95_cm = 0.0;
  double uncalibrated_trajectory_error_p95_cm = 0.0;
  double distance_m = 0.0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  std::string end_reason;
};

// Coverage grid: cells of `cell_m` whose centre is at least `robot_radius_m` from every obstacle and
// wall and connected to `start` count as reachable free area.
ExplorationSummary summarizeExploration(const ExplorationRecord& record, double robot_radius_m,
                                        double cell_m = 0.05, double coverage_radius_m = 0.25);

// Heading error (estimated − true, wrapped to (−180°, 180°]) at each trajectory sample, paired by index as
// summarizeExploration pairs them (the samples are taken together); `estimate_world` in the world frame.
struct HeadingErrorSample {
  double t_s = 0.0;
  double error_deg = 0.0;
};
std::vector<HeadingErrorSample> headingErrors(const std::vector<StampedPose>& truth,
                                              const std::vector<StampedPose>& estimate_world);

// Writes into `folder` (created if missing), each file atomically: summary.yaml, fig8.png, fig9.png (true
// and estimated heading over time, below it headingErrors), fig10a.png, nodes_truth.tum,
// nodes_estimated.tum, trajectory_truth.tum, trajectory_estimated.tum, trajectory_uncalibrated.tum (all
// in the world frame), events.csv and graph.yaml (the project's view-graph file).
void writeExplorationResults(const ExplorationRecord& record, const ExplorationSummary& summary,
                             const std::string& folder);

}  // namespace vgn
