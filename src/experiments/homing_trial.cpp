#include "view_graph_nav/experiments/homing_trial.h"

#include <algorithm>
#include <cmath>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/motion/wheel_odometry.h"

namespace vgn {

namespace {

// Simulation steps per period of a rate (at least one).
long stepsPer(double rate_hz, double step_s) { return std::max(1L, std::lround(1.0 / (rate_hz * step_s))); }

}  // namespace

void HomingTrialOptions::validate() const {
  homing.validate();
  simulation.validate();
  odometry.validate();
  warping.validate();
  requirePositive("HomingTrialOptions", "control_rate_hz", control_rate_hz);
  requirePositive("HomingTrialOptions", "snapshot_rate_hz", snapshot_rate_hz);
  if (control_rate_hz * simulation.step_s > 1.0 + 1e-9) {
    throw InvalidArgument(
        "HomingTrialOptions: control_rate_hz: expected at most 1 / simulation.step_s, got " +
        formatNumber(control_rate_hz));
  }
  if (snapshot_rate_hz * simulation.step_s > 1.0 + 1e-9) {
    throw InvalidArgument(
        "HomingTrialOptions: snapshot_rate_hz: expected at most 1 / simulation.step_s, got " +
        formatNumber(snapshot_rate_hz));
  }
  requirePositive("HomingTrialOptions", "max_duration_s", max_duration_s);
  if (!std::isfinite(path_sample_s) || path_sample_s < 0.0) {
    throw InvalidArgument("HomingTrialOptions: path_sample_s: expected a non-negative number, got " +
                          formatNumber(path_sample_s));
  }
}

HomingTrialRunner::HomingTrialRunner(const Arena& arena, const RobotDescription& robot,
                                     const HomingTrialOptions& options)
    : arena_(arena),
      robot_(robot),
      options_((options.validate(), options)),
      renderer_(arena, robot.camera),
      homing_(makeSnapshotHoming(options.method, robot.camera.pixels, options.warping)) {}

Snapshot HomingTrialRunner::recordSnapshot(const Pose2& pose, std::uint64_t seed) const {
  Random noise(seed);
  return renderer_.render(pose, options_.image_noise ? &noise : nullptr);
}

Snapshot HomingTrialRunner::renderClean(const Pose2& pose) const { return renderer_.render(pose, nullptr); }

HomingTrialResult HomingTrialRunner::run(const HomingTarget& target, const Pose2& start, std::uint64_t seed,
                                         const std::optional<Eigen::Vector2d>& metric_goal_world) const {
  Random rng(seed);
  SimulationOptions sim_options = options_.simulation;
  sim_options.seed = rng.childSeed();
  Simulation sim(arena_, robot_, sim_options);
  std::string why;
  if (!sim.setPose(start, &why)) {
    throw InvalidArgument("HomingTrialRunner::run: start pose (" + formatNumber(start.x) + ", " +
                          formatNumber(start.y) + ") is not free: " + why);
  }
  WheelOdometry odometry(robot_.drive, options_.odometry);
  CombinedHoming controller(robot_.ir.sensors, homing_, options_.homing, rng.childSeed());
  Random noise(rng.childSeed());

  const double step_s = sim_options.step_s;
  const long control_every = stepsPer(options_.control_rate_hz, step_s);
  const long snapshot_every = stepsPer(options_.snapshot_rate_hz, step_s);
  const long encoder_every = stepsPer(sim_options.encoder_rate_hz, step_s);
  const long path_every = options_.path_sample_s > 0.0 ? stepsPer(1.0 / options_.path_sample_s, step_s) : 0;
  const double encoder_dt_s = static_cast<double>(encoder_every) * step_s;
  const long max_steps = std::lround(options_.max_duration_s / step_s);

  // The odometry frame's origin is the start pose (the odometry node starts at zero there).
  std::optional<Eigen::Vector2d> metric_goal_odom;
  if (metric_goal_world) metric_goal_odom = transformPoint(inverse(start), *metric_goal_world);

  HomingTrialResult result;
  result.start_pose = sim.pose();
  controller.start(sim.time_s(), odometry.pose(), target.snapshot, metric_goal_odom);

  IrReadings ir(robot_.ir.sensors.size(), 0);
  StampedSnapshot latest;
  bool has_snapshot = false;
  SimulationStep out;
  if (path_every > 0) result.path.push_back({sim.time_s(), sim.pose()});
  while (controller.running() && sim.steps() < max_steps) {
    sim.step(&out);
    if (out.encoders_due) odometry.addTicks(out.ticks.left, out.ticks.right, encoder_dt_s, &why);
    if (out.ir_due) ir = out.ir;
    if (sim.world().inContact()) ++result.contact_steps;
    const long n = sim.steps();
    const double t = sim.time_s();
    if (n % snapshot_every == 0 && (!options_.render_on_demand || controller.wantsSnapshot())) {
      latest.stamp_s = t;
      latest.snapshot = renderer_.render(sim.pose(), options_.image_noise ? &noise : nullptr);
      has_snapshot = true;
      ++result.snapshots_rendered;
    }
    if (n % control_every == 0) {
      const VelocityCommand command =
          controller.update(t, odometry.pose(), ir, has_snapshot ? &latest : nullptr);
      sim.setCommand(command.v_m_per_s, command.omega_rad_per_s);
    }
    if (path_every > 0 && n % path_every == 0) result.path.push_back({t, sim.pose()});
  }
  if (path_every > 0 && (result.path.empty() || result.path.back().t_s < sim.time_s())) {
    result.path.push_back({sim.time_s(), sim.pose()});
  }

  const HomingStatus& status = controller.status();
  result.timed_out = controller.running();
  if (result.timed_out) controller.cancel(sim.time_s());
  result.success = status.state == HomingState::kSucceeded;
  result.reason = status.reason;
  result.message = result.timed_out
                       ? "trial ended by max_duration_s after " + formatNumber(options_.max_duration_s) + " s"
                       : status.message;
  result.iterations = status.iterations;
  result.avoidance_episodes = status.avoidance_episodes;
  result.duration_s = sim.time_s();
  result.final_pose = sim.pose();
  result.final_odometry_pose = odometry.pose();
  result.final_error_m = (result.final_pose.position() - target.pose.position()).norm();
  result.final_heading_error_rad = wrapAngle(result.final_pose.theta - target.pose.theta);
  result.pose_change = status.pose_change;
  result.pose_change_covariance = status.pose_change_covariance;
  result.true_pose_change = between(result.start_pose, result.final_pose);
  result.has_heading_offset = status.has_heading_offset;
  result.heading_offset_rad = status.heading_offset_rad;
  result.last_similarity = status.last_similarity;
  return result;
}

HomingTrialResult runHomingTrial(const Arena& arena, const RobotDescription& robot, const Pose2& home_pose,
                                 const Pose2& start, const HomingTrialOptions& options, std::uint64_t seed) {
  const HomingTrialRunner runner(arena, robot, options);
  Random rng(seed);
  HomingTarget target{home_pose, runner.recordSnapshot(home_pose, rng.childSeed())};
  return runner.run(target, start, rng.childSeed());
}

}  // namespace vgn
