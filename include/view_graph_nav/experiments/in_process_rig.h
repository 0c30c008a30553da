// The nodes' wiring in process — the simulated robot (Box2D world, encoders, IR), the panorama renderer
// at the true pose, wheel odometry, the polar move and the combined homing controller (Fig. 2), and the
// mapper — and the executor that serves a planner's requests on it, stepped on one clock. The
// exploration run (ExplorationPlanner) and the route run (RouteFollower) share both, so that a request
// is executed the same way in both, and as the explorer node executes it through the nodes.
//
// A planner here is anything with the executor interface of ExplorationPlanner: onOdometry, onProximity,
// onView, next, onMoveFinished, onHomeFinished.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>

#include "view_graph_nav/core/number_format.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/experiments/exploration_run.h"
#include "view_graph_nav/exploration/mapper_client.h"
#include "view_graph_nav/motion/wheel_odometry.h"
#include "view_graph_nav/sim/panorama_renderer.h"

namespace vgn {

struct InProcessRig {
  // Draws the seeds of the simulation, the image noise and the avoidance from `rng`, in this order.
  InProcessRig(const Arena& arena, const RobotDescription& robot, const ExplorationRunOptions& options, Random* rng);

  Snapshot render() { return renderer.render(sim.pose(), options.image_noise ? &image_noise : nullptr); }

  ExplorationRunOptions options;
  std::size_t ir_sensor_count = 0;
  SimulationOptions sim_options;
  Simulation sim;
  PanoramaRenderer renderer;
  Random image_noise;
  WheelOdometry odometry;
  std::shared_ptr<const SnapshotHoming> method;
  CombinedHoming homing;
  PolarMove move;
  GraphMapper mapper;
  InProcessMapper client{&mapper};
};

// What the caller records while the executor runs.
struct ExecutorHooks {
  std::function<void(double t_s)> sample;  // every trajectory_sample_s of sim time
  // "move_result" / "home_result" (detail: the outcome; a success with the similarity of its last view)
  // and each request (event = its type name).
  std::function<void(double t_s, const std::string& event, const ExplorationRequest& request, const std::string& detail)>
      event;
  std::function<void()> after_decision;  // around every next() (e.g. to note the true pose of new nodes)
};

// Serves `planner`'s requests until it returns kFinished (true) or the simulation reaches `max_steps`
// steps (false). Adds the true path length driven to *distance_m.
template <typename Planner>
bool executeRequests(InProcessRig& rig, Planner& planner, long max_steps, const ExecutorHooks& hooks,
                     double* distance_m) {
  enum class Phase { kSettling, kMoving, kHoming, kDone };
  enum class Pending { kNone, kMove, kHome };
  const ExplorationRunOptions& o = rig.options;
  auto stepsPer = [&](double rate_hz) { return std::max(1L, std::lround(1.0 / (rate_hz * rig.sim_options.step_s))); };
  const long control_every = stepsPer(o.control_rate_hz);
  const long snapshot_every = stepsPer(o.snapshot_rate_hz);
  const long encoder_every = stepsPer(rig.sim_options.encoder_rate_hz);
  const long sample_every = stepsPer(1.0 / o.trajectory_sample_s);
  const double encoder_dt_s = static_cast<double>(encoder_every) * rig.sim_options.step_s;
  Phase phase = Phase::kSettling;
  Pending pending = Pending::kNone;
  MoveResult move_result = MoveResult::kReached;
  HomeResult home_result;
  double settle_until = rig.sim.time_s() + o.settle_s;
  IrReadings ir(rig.ir_sensor_count, 0);
  StampedSnapshot latest;
  bool has_snapshot = false;
  ExplorationRequest request;
  SimulationStep out;
  std::string why;
  Eigen::Vector2d last_position = rig.sim.pose().position();
  auto settle = [&](double t) {
    phase = Phase::kSettling;
    settle_until = t + o.settle_s;
  };
  while (phase != Phase::kDone && rig.sim.steps() < max_steps) {
    rig.sim.step(&out);
    if (out.encoders_due) rig.odometry.addTicks(out.ticks.left, out.ticks.right, encoder_dt_s, &why);
    if (out.ir_due) {
      ir = out.ir;
      planner.onProximity(ir);
    }
    const long n = rig.sim.steps();
    const double t = rig.sim.time_s();
    *distance_m += (rig.sim.pose().position() - last_position).norm();
    last_position = rig.sim.pose().position();
    if (n % sample_every == 0 && hooks.sample) hooks.sample(t);
    if (n % control_every != 0) continue;
    planner.onOdometry(t, rig.odometry.pose(), rig.odometry.covariance());

    VelocityCommand command;
    if (phase == Phase::kMoving) {
      command = rig.move.update(t, rig.odometry.pose(), ir);
      if (request.watch && n % snapshot_every == 0 && rig.move.running() && planner.onView(t, rig.render())) {
        rig.move.cancel();
        move_result = MoveResult::kStopped;
        command = {};
        settle(t);
      } else if (rig.move.finished()) {
        const PolarMoveStatus s = rig.move.status();
        move_result = s == PolarMoveStatus::kDone      ? MoveResult::kReached
                      : s == PolarMoveStatus::kBlocked ? MoveResult::kBlocked
                                                       : MoveResult::kFailed;
        command = {};
        settle(t);
      }
    } else if (phase == Phase::kHoming) {
      if (rig.homing.wantsSnapshot() && n % snapshot_every == 0) {
        latest.stamp_s = t;
        latest.snapshot = rig.render();
        has_snapshot = true;
      }
      command = rig.homing.update(t, rig.odometry.pose(), ir, has_snapshot ? &latest : nullptr);
      if (rig.homing.finished()) {
        const HomingStatus& s = rig.homing.status();
        home_result.success = s.state == HomingState::kSucceeded;
        home_result.heading_offset_rad = s.heading_offset_rad;
        home_result.reason = toString(s.reason);
        home_result.avoidance_episodes = s.avoidance_episodes;
        home_result.similarity = s.similarity();
        command = {};
        settle(t);
      }
    } else if (phase == Phase::kSettling && t >= settle_until) {
      const Snapshot view = rig.render();
      if (pending == Pending::kMove) {
        if (hooks.event) hooks.event(t, "move_result", request, toString(move_result));
        planner.onMoveFinished(t, move_result, view);
      }
      if (pending == Pending::kHome) {
        if (hooks.event) {
          std::string detail = home_result.reason;
          if (home_result.success) {
            const std::string similarity = std::isfinite(home_result.similarity)
                                               ? "similarity " + formatSignificant(home_result.similarity, 3)
                                               : "no estimate";
            detail = rig.homing.status().converged ? "success (converged; " + similarity + ")"
                                                   : "success (" + similarity + ")";
          }
          hooks.event(t, "home_result", request, detail);
        }
        planner.onHomeFinished(t, home_result, view);
      }
      if (hooks.after_decision) hooks.after_decision();
      request = planner.next(t, view);
      if (hooks.after_decision) hooks.after_decision();
      if (hooks.event) hooks.event(t, toString(request.type), request, request.description);
      pending = Pending::kNone;
      switch (request.type) {
        case ExplorationRequest::Type::kMove:
          rig.move.start(t, rig.odometry.pose(), request.move);
          pending = Pending::kMove;
          phase = Phase::kMoving;
          break;
        case ExplorationRequest::Type::kHome:
          rig.homing.start(t, rig.odometry.pose(), rig.mapper.graph().node(request.node).snapshot,
                           request.metric_goal_odom);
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
    rig.sim.setCommand(command.v_m_per_s, command.omega_rad_per_s);
  }
  return phase == Phase::kDone;
}

}  // namespace vgn
