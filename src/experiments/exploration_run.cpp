#include "view_graph_nav/experiments/exploration_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/exploration/mapper_client.h"
#include "view_graph_nav/motion/wheel_odometry.h"
#include "view_graph_nav/vision/panorama_renderer.h"

namespace vgn {

namespace {

long stepsPer(double rate_hz, double step_s) { return std::max(1L, std::lround(1.0 / (rate_hz * step_s))); }

MoveResult moveResultOf(PolarMoveStatus status) {
  switch (status) {
    case PolarMoveStatus::kDone: return MoveResult::kReached;
    case PolarMoveStatus::kBlocked: return MoveResult::kBlocked;
    default: return MoveResult::kFailed;
  }
}

// The executor's phases: one request of the planner at a time, and a pause at rest before the view that
// reports its outcome (the nodes' executor waits for a snapshot stamped after settle_s in the same way).
enum class Phase { kSettling, kMoving, kHoming, kDone };
enum class Pending { kNone, kMove, kHome };

}  // namespace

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

ExplorationRecord runExploration(const Arena& arena, const RobotDescription& robot, const Pose2& start,
                                 const ExplorationRunOptions& options, std::uint64_t seed) {
  options.validate();
  const auto wall_start = std::chrono::steady_clock::now();
  Random rng(seed);
  SimulationOptions sim_options = options.simulation;
  sim_options.seed = rng.childSeed();
  Simulation sim(arena, robot, sim_options);
  std::string why;
  if (!sim.setPose(start, &why)) {
    throw InvalidArgument("runExploration: start pose (" + formatNumber(start.x) + ", " + formatNumber(start.y) +
                          ") is not free: " + why);
  }
  const PanoramaRenderer renderer(arena, robot.camera);
  Random image_noise(rng.childSeed());
  WheelOdometry odometry(robot.drive, options.odometry);
  std::shared_ptr<const SnapshotHoming> method(makeSnapshotHoming(options.method, robot.camera.pixels, options.warping));
  CombinedHoming homing(robot.ir.sensors, method, options.homing, rng.childSeed());
  PolarMove move(IrSectors(robot.ir.sensors, options.homing.avoidance.front_half_width_rad,
                           options.homing.avoidance.rear_half_width_rad),
                 options.homing.move);
  GraphMapper mapper(options.mapper);
  InProcessMapper client(&mapper);
  ExplorationPlanner planner(options.planner, &client, rng.childSeed());

  ExplorationRecord record;
  record.arena = arena;
  record.seed = seed;
  record.world_from_map = sim.pose();

  const double step_s = sim_options.step_s;
  const long control_every = stepsPer(options.control_rate_hz, step_s);
  const long snapshot_every = stepsPer(options.snapshot_rate_hz, step_s);
  const long encoder_every = stepsPer(sim_options.encoder_rate_hz, step_s);
  const long sample_every = stepsPer(1.0 / options.trajectory_sample_s, step_s);
  const double encoder_dt_s = static_cast<double>(encoder_every) * step_s;
  const long max_steps = std::lround(options.max_sim_time_s / step_s);
  // The uncalibrated estimate: the same encoder stream integrated by a second odometry that is never
  // corrected (the odometry node's own output; map → odom is what recalibration changes).
  auto render = [&]() { return renderer.render(sim.pose(), options.image_noise ? &image_noise : nullptr); };
  auto sample = [&](double t) {
    record.trajectory_truth.push_back({t, sim.pose()});
    record.trajectory_estimated.push_back({t, compose(mapper.mapFromOdom(), odometry.pose())});
    record.trajectory_uncalibrated.push_back({t, odometry.pose()});
  };
  auto noteNewNodes = [&]() {
    while (static_cast<int>(record.node_truth.size()) < mapper.graph().nodeCount()) {
      record.node_truth.push_back(sim.pose());
    }
  };

  planner.start(sim.time_s(), odometry.pose(), odometry.covariance());
  Phase phase = Phase::kSettling;
  Pending pending = Pending::kNone;
  MoveResult move_result = MoveResult::kReached;
  HomeResult home_result;
  double settle_until = sim.time_s() + options.settle_s;
  IrReadings ir(robot.ir.sensors.size(), 0);
  StampedSnapshot latest;
  bool has_snapshot = false;
  ExplorationRequest request;
  SimulationStep out;
  Eigen::Vector2d last_position = sim.pose().position();
  sample(sim.time_s());

  while (phase != Phase::kDone && sim.steps() < max_steps) {
    sim.step(&out);
    if (out.encoders_due) odometry.addTicks(out.ticks.left, out.ticks.right, encoder_dt_s, &why);
    if (out.ir_due) ir = out.ir;
    const long n = sim.steps();
    const double t = sim.time_s();
    record.distance_m += (sim.pose().position() - last_position).norm();
    last_position = sim.pose().position();
    if (n % sample_every == 0) sample(t);
    if (n % control_every != 0) continue;
    planner.onOdometry(t, odometry.pose(), odometry.covariance());

    VelocityCommand command;
    if (phase == Phase::kMoving) {
      command = move.update(t, odometry.pose(), ir);
      if (request.watch && n % snapshot_every == 0 && move.running() && planner.onView(t, render())) {
        move.cancel();
        move_result = MoveResult::kStopped;
        command = {};
        phase = Phase::kSettling;
        settle_until = t + options.settle_s;
      } else if (move.finished()) {
        move_result = moveResultOf(move.status());
        command = {};
        phase = Phase::kSettling;
        settle_until = t + options.settle_s;
      }
    } else if (phase == Phase::kHoming) {
      if (homing.wantsSnapshot() && n % snapshot_every == 0) {
        latest.stamp_s = t;
        latest.snapshot = render();
        has_snapshot = true;
      }
      command = homing.update(t, odometry.pose(), ir, has_snapshot ? &latest : nullptr);
      if (homing.finished()) {
        const HomingStatus& s = homing.status();
        home_result.success = s.state == HomingState::kSucceeded;
        home_result.heading_offset_rad = s.heading_offset_rad;
        home_result.reason = toString(s.reason);
        command = {};
        phase = Phase::kSettling;
        settle_until = t + options.settle_s;
      }
    } else if (phase == Phase::kSettling && t >= settle_until) {
      const Snapshot view = render();
      if (pending == Pending::kMove) planner.onMoveFinished(t, move_result, view);
      if (pending == Pending::kHome) planner.onHomeFinished(t, home_result, view);
      noteNewNodes();
      request = planner.next(t, view);
      noteNewNodes();
      pending = Pending::kNone;
      switch (request.type) {
        case ExplorationRequest::Type::kMove:
          move.start(t, odometry.pose(), request.move);
          pending = Pending::kMove;
          phase = Phase::kMoving;
          break;
        case ExplorationRequest::Type::kHome:
          homing.start(t, odometry.pose(), mapper.graph().node(request.node).snapshot, request.metric_goal_odom);
          has_snapshot = false;
          pending = Pending::kHome;
          phase = Phase::kHoming;
          break;
        case ExplorationRequest::Type::kWait:
          settle_until = t + 1.0;
          break;
        case ExplorationRequest::Type::kFinished:
          phase = Phase::kDone;
          break;
      }
    }
    sim.setCommand(command.v_m_per_s, command.omega_rad_per_s);
  }
  sample(sim.time_s());
  record.graph = mapper.graph();
  record.status = planner.status();
  if (phase != Phase::kDone) {
    record.status.finished = true;
    record.status.end_reason = "sim_time_limit";
  }
  record.sim_time_s = sim.time_s();
  record.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return record;
}

}  // namespace vgn
