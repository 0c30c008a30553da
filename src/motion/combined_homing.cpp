#include "view_graph_nav/motion/combined_homing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/vision/snapshot_ops.h"

namespace vgn {

namespace {

bool finitePose(const Pose2& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta); }

// Bearing (robot frame) and distance of a point (odometry frame) seen from a pose.
PolarMotion vectorTo(const Pose2& pose, const Eigen::Vector2d& goal) {
  const Eigen::Vector2d delta = goal - pose.position();
  PolarMotion v;
  v.distance_m = delta.norm();
  v.turn_rad = v.distance_m > 0.0 ? wrapAngle(std::atan2(delta.y(), delta.x()) - pose.theta) : 0.0;
  return v;
}

}  // namespace

const char* toString(HomingState state) {
  switch (state) {
    case HomingState::kIdle: return "idle";
    case HomingState::kRunning: return "running";
    case HomingState::kSucceeded: return "succeeded";
    case HomingState::kFailed: return "failed";
  }
  return "unknown";
}

const char* toString(HomingFailure reason) {
  switch (reason) {
    case HomingFailure::kNone: return "";
    case HomingFailure::kTooManyIterations: return "too_many_iterations";
    case HomingFailure::kRepeatedAvoidance: return "repeated_avoidance";
    case HomingFailure::kCancelled: return "cancelled";
    case HomingFailure::kSnapshotTimeout: return "snapshot_timeout";
    case HomingFailure::kInvalidSnapshot: return "invalid_snapshot";
  }
  return "unknown";
}

const char* toString(HomingPhase phase) {
  switch (phase) {
    case HomingPhase::kIdle: return "idle";
    case HomingPhase::kMetricVector: return "metric_vector";
    case HomingPhase::kAvoiding: return "avoiding";
    case HomingPhase::kStopping: return "stopping";
    case HomingPhase::kAwaitingSnapshot: return "awaiting_snapshot";
    case HomingPhase::kVisualStep: return "visual_step";
    case HomingPhase::kFinished: return "finished";
  }
  return "unknown";
}

void CombinedHomingOptions::validate() const {
  constexpr const char* kWhere = "CombinedHomingOptions";
  avoidance.validate();
  move.validate();
  relative_integrator.validate();
  requirePositive(kWhere, "landmark_distance_m", landmark_distance_m);
  requirePositive(kWhere, "step_gain", step_gain);
  requirePositive(kWhere, "max_step_m", max_step_m);
  if (!std::isfinite(success_distance_ratio) || success_distance_ratio < 0.0 ||
      success_distance_ratio >= 1.0) {
    throwExpected(kWhere, "success_distance_ratio", "a number in [0, 1)",
                  formatNumber(success_distance_ratio));
  }
  requireAtLeast(kWhere, "success_iterations", success_iterations, 1);
  if (max_iterations < success_iterations) {
    throwExpected(kWhere, "max_iterations",
                  "at least success_iterations (" + std::to_string(success_iterations) + ")",
                  std::to_string(max_iterations));
  }
  if (!std::isfinite(reversal_step_factor) || reversal_step_factor <= 0.0 || reversal_step_factor > 1.0) {
    throwExpected(kWhere, "reversal_step_factor", "a number in (0, 1]", formatNumber(reversal_step_factor));
  }
  requireNonNegative(kWhere, "converged_step_m", converged_step_m);
  requireNonNegative(kWhere, "step_deflection_m", step_deflection_m);
  requireAtLeast(kWhere, "max_avoidance_episodes", max_avoidance_episodes, 1);
  requireNonNegative(kWhere, "settle_s", settle_s);
  requirePositive(kWhere, "snapshot_timeout_s", snapshot_timeout_s);
}

BodyIncrement arcIncrementBetween(const Pose2& from, const Pose2& to) {
  BodyIncrement inc;
  inc.dtheta_rad = wrapAngle(to.theta - from.theta);
  const Eigen::Vector2d local = rotation(from.theta).transpose() * (to.position() - from.position());
  const double chord = local.norm();
  if (chord < 1e-12) return inc;
  // An arc of length s turning by dθ has the chord 2·(s/dθ)·sin(dθ/2) at the angle dθ/2 from the start
  // heading (forward) or opposite to it (backward).
  const double half = 0.5 * inc.dtheta_rad;
  const double arc_per_chord = std::abs(half) < 1e-9 ? 1.0 : half / std::sin(half);
  const bool forward = local.x() * std::cos(half) + local.y() * std::sin(half) >= 0.0;
  inc.ds_m = (forward ? 1.0 : -1.0) * chord * arc_per_chord;
  return inc;
}

namespace {

// The trial's own steps stop at an obstacle and hand over to the avoidance layer (Fig. 2), unless
// step_deflection_m lets them slide past one as move goals do (PolarMoveOptions::max_deflection_m).
PolarMoveOptions stepMoveOptions(const CombinedHomingOptions& options) {
  PolarMoveOptions move = options.move;
  move.max_deflection_m = options.step_deflection_m;
  return move;
}

}  // namespace

CombinedHoming::CombinedHoming(const std::vector<IrSensorPlacement>& sensors,
                               std::shared_ptr<const SnapshotHoming> homing,
                               const CombinedHomingOptions& options, std::uint64_t seed)
    : options_((options.validate(), options)),
      homing_(std::move(homing)),
      avoidance_(sensors, options.avoidance, seed),
      move_(avoidance_.sectors(), stepMoveOptions(options)),
      relative_(options.relative_integrator) {
  if (!homing_) throw InvalidArgument("CombinedHoming: expected a snapshot homing method, got none");
}

void CombinedHoming::start(double t_s, const Pose2& odom_pose, const Snapshot& home,
                           const std::optional<Eigen::Vector2d>& metric_goal_odom) {
  if (!std::isfinite(t_s) || !finitePose(odom_pose)) {
    throw InvalidArgument("CombinedHoming::start: expected a finite time and odometry pose");
  }
  if (metric_goal_odom && !metric_goal_odom->allFinite()) {
    throw InvalidArgument("CombinedHoming::start: expected a finite metric goal");
  }
  requireValidSnapshot(home, "CombinedHoming::start: home snapshot");
  home_ = home;
  metric_goal_ = metric_goal_odom;
  avoidance_.abort();
  avoidance_.resetEpisodes();
  move_.cancel();
  relative_.reset();
  last_odom_ = odom_pose;
  has_used_snapshot_ = false;
  has_last_step_ = false;
  resume_metric_ = false;
  status_ = HomingStatus{};
  status_.state = HomingState::kRunning;
  status_.started_s = t_s;
  if (metric_goal_) {
    move_.startTowards(t_s, odom_pose, *metric_goal_);
    status_.phase = HomingPhase::kMetricVector;
    status_.home_vector = vectorTo(odom_pose, *metric_goal_);
  } else {
    enterStopping(t_s);
  }
}

void CombinedHoming::startWithVector(double t_s, const Pose2& odom_pose, const Snapshot& home,
                                     const PolarMotion& metric_vector) {
  if (!std::isfinite(metric_vector.turn_rad) || !std::isfinite(metric_vector.distance_m)) {
    throw InvalidArgument("CombinedHoming::startWithVector: expected a finite metric vector");
  }
  if (!finitePose(odom_pose))
    throw InvalidArgument("CombinedHoming::startWithVector: expected a finite pose");
  start(t_s, odom_pose, home, applyMotion(odom_pose, metric_vector).position());  // eq. 3
}

void CombinedHoming::enterStopping(double t_s) {
  status_.phase = HomingPhase::kStopping;
  stop_s_ = t_s;
}

void CombinedHoming::startAvoidance(double t_s, const IrReadings& ir) {
  move_.cancel();
  has_last_step_ = false;  // the robot is elsewhere afterwards: no reversal to compare with
  avoidance_.begin(t_s, ir);
  status_.avoidance_episodes = avoidance_.episodes();
  status_.phase = HomingPhase::kAvoiding;
}

void CombinedHoming::refreshPoseChange() {
  status_.pose_change = relative_.pose();
  status_.pose_change_covariance = relative_.covariance();
}

void CombinedHoming::addOdometryIncrement(const BodyIncrement& increment) {
  if (!std::isfinite(increment.ds_m) || !std::isfinite(increment.dtheta_rad)) {
    throw InvalidArgument("CombinedHoming::addOdometryIncrement: expected a finite increment");
  }
  if (!running()) return;
  relative_.addIncrement(increment);
  refreshPoseChange();
}

void CombinedHoming::succeed(double t_s, const Snapshot& current) {
  status_.state = HomingState::kSucceeded;
  status_.reason = HomingFailure::kNone;
  status_.phase = HomingPhase::kFinished;
  status_.finished_s = t_s;
  status_.heading_offset_rad = headingOffset(current, home_);  // eq. 15
  status_.has_heading_offset = true;
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer),
                "home reached after %d iterations%s (similarity %.3f, heading offset %.1f deg)",
                status_.iterations, status_.converged ? ", the damped steps converged" : "",
                status_.last_similarity, radToDeg(status_.heading_offset_rad));
  status_.message = buffer;
}

void CombinedHoming::fail(double t_s, HomingFailure reason, const std::string& message) {
  avoidance_.abort();
  move_.cancel();
  status_.state = HomingState::kFailed;
  status_.reason = reason;
  status_.phase = HomingPhase::kFinished;
  status_.finished_s = t_s;
  status_.message = message;
}

void CombinedHoming::cancel(double t_s) {
  if (running()) fail(t_s, HomingFailure::kCancelled, "cancelled");
}

VelocityCommand CombinedHoming::update(double t_s, const Pose2& odom_pose, const IrReadings& ir,
                                       const StampedSnapshot* snapshot) {
  if (!std::isfinite(t_s) || !finitePose(odom_pose)) {
    throw InvalidArgument("CombinedHoming::update: expected a finite time and odometry pose");
  }
  avoidance_.sectors().checkSize(ir);
  if (snapshot && !std::isfinite(snapshot->stamp_s)) {
    throw InvalidArgument("CombinedHoming::update: expected a finite snapshot stamp");
  }
  if (!running()) return {};

  if (options_.integrate_odometry_poses) relative_.addIncrement(arcIncrementBetween(last_odom_, odom_pose));
  last_odom_ = odom_pose;
  refreshPoseChange();

  // One pass through the phases; a phase that ends falls through to the next in the same tick.
  switch (status_.phase) {
    case HomingPhase::kMetricVector: {
      status_.home_vector = vectorTo(odom_pose, *metric_goal_);
      return afterMoveUpdate(t_s, ir, move_.update(t_s, odom_pose, ir));
    }
    case HomingPhase::kAvoiding: {
      const VelocityCommand command = avoidance_.update(t_s, ir);
      if (avoidance_.active()) return command;
      if (avoidance_.episodes() >= options_.max_avoidance_episodes) {
        fail(t_s, HomingFailure::kRepeatedAvoidance,
             "aborted after " + std::to_string(avoidance_.episodes()) + " obstacle-avoidance episodes");
        return {};
      }
      if (resume_metric_) {
        move_.startTowards(t_s, odom_pose, *metric_goal_);
        status_.phase = HomingPhase::kMetricVector;
        status_.home_vector = vectorTo(odom_pose, *metric_goal_);
        return afterMoveUpdate(t_s, ir, move_.update(t_s, odom_pose, ir));
      }
      enterStopping(t_s);
      return {};
    }
    case HomingPhase::kVisualStep: return afterMoveUpdate(t_s, ir, move_.update(t_s, odom_pose, ir));
    case HomingPhase::kStopping:
      if (t_s - stop_s_ < options_.settle_s) return {};
      status_.phase = HomingPhase::kAwaitingSnapshot;
      snapshot_after_s_ = stop_s_ + options_.settle_s;
      awaiting_since_s_ = t_s;
      [[fallthrough]];
    case HomingPhase::kAwaitingSnapshot: {
      const bool fresh = snapshot && snapshot->stamp_s >= snapshot_after_s_ &&
                         (!has_used_snapshot_ || snapshot->stamp_s > last_used_stamp_s_);
      if (fresh) return processSnapshot(t_s, odom_pose, ir, *snapshot);
      if (t_s - awaiting_since_s_ > options_.snapshot_timeout_s) {
        fail(t_s, HomingFailure::kSnapshotTimeout,
             "no snapshot stamped after " + formatNumber(snapshot_after_s_) + " s within " +
                 formatNumber(options_.snapshot_timeout_s) + " s");
      }
      return {};
    }
    case HomingPhase::kIdle:
    case HomingPhase::kFinished: break;
  }
  return {};
}

VelocityCommand CombinedHoming::afterMoveUpdate(double t_s, const IrReadings& ir, VelocityCommand command) {
  // Subsumption: avoidance (when forced by a blocked move) suppresses both homing layers.
  switch (move_.status()) {
    case PolarMoveStatus::kDone: enterStopping(t_s); return {};
    case PolarMoveStatus::kBlocked:
      // Backing up, the rear sensors stopped the step: the robot stands clear, look again.
      if (move_.reverse()) {
        enterStopping(t_s);
        return {};
      }
      [[fallthrough]];
    case PolarMoveStatus::kTimedOut:
      resume_metric_ = status_.phase == HomingPhase::kMetricVector;
      startAvoidance(t_s, ir);
      return avoidance_.update(t_s, ir);
    default: return command;
  }
}

VelocityCommand CombinedHoming::processSnapshot(double t_s, const Pose2& odom_pose, const IrReadings& ir,
                                                const StampedSnapshot& snapshot) {
  has_used_snapshot_ = true;
  last_used_stamp_s_ = snapshot.stamp_s;
  HomingEstimate estimate;
  try {
    estimate = homing_->estimate(home_, snapshot.snapshot);
  } catch (const InvalidArgument& e) {
    fail(t_s, HomingFailure::kInvalidSnapshot, std::string("unusable snapshot: ") + e.what());
    return {};
  }
  ++status_.iterations;
  status_.has_estimate = true;
  status_.last_estimate = estimate;
  status_.last_similarity = estimate.similarity;
  status_.home_vector.turn_rad = estimate.home_direction_rad;
  status_.home_vector.distance_m = estimate.distance_ratio * options_.landmark_distance_m;

  // The paper's stop criterion p ≈ (ρ, 0) (eq. 6): the warping sees no distance to go.
  if (estimate.distance_ratio <= options_.success_distance_ratio + 1e-12) {
    ++status_.zero_ratio_streak;
    if (status_.zero_ratio_streak >= options_.success_iterations) {
      succeed(t_s, snapshot.snapshot);
      return {};
    }
  } else {
    status_.zero_ratio_streak = 0;
  }
  if (status_.iterations >= options_.max_iterations) {
    fail(t_s, HomingFailure::kTooManyIterations,
         "no success after " + std::to_string(status_.iterations) + " iterations (last similarity " +
             formatNumber(estimate.similarity) + ", distance ratio " + formatNumber(estimate.distance_ratio) +
             ")");
    return {};
  }
  if (status_.zero_ratio_streak > 0) {
    // Nothing to drive: confirm with the next fresh snapshot from the same place.
    status_.phase = HomingPhase::kAwaitingSnapshot;
    awaiting_since_s_ = t_s;
    return {};
  }
  PolarMotion step;
  step.turn_rad = estimate.home_direction_rad;
  const double direction = wrapAngle(odom_pose.theta + step.turn_rad);
  if (has_last_step_ && std::cos(direction - last_step_direction_) < 0.0) {
    ++status_.reversals;
    status_.step_scale *= options_.reversal_step_factor;
  }
  step.distance_m = status_.step_scale *
                    std::min(options_.max_step_m,
                             options_.step_gain * estimate.distance_ratio * options_.landmark_distance_m);
  if (status_.reversals > 0 && step.distance_m < options_.converged_step_m) {
    status_.converged = true;
    succeed(t_s, snapshot.snapshot);
    return {};
  }
  has_last_step_ = true;
  last_step_direction_ = direction;
  const bool reverse = options_.reverse_steps && std::abs(step.turn_rad) > 0.5 * kPi &&
                       !avoidance_.sectors().obstacleBehind(ir, options_.move.obstacle_threshold);
  if (reverse) step.turn_rad = wrapAngle(step.turn_rad + kPi);
  move_.start(t_s, odom_pose, step, reverse);
  status_.phase = HomingPhase::kVisualStep;
  return afterMoveUpdate(t_s, ir, move_.update(t_s, odom_pose, ir));
}

void parseCombinedHomingOptions(const YamlReader& c, CombinedHomingOptions* options) {
  CombinedHomingOptions& h = *options;
  h.landmark_distance_m = c.positiveDouble("landmark_distance_m", h.landmark_distance_m);
  h.step_gain = c.positiveDouble("step_gain", h.step_gain);
  h.max_step_m = c.positiveDouble("max_step_m", h.max_step_m);
  h.success_distance_ratio = c.unitDouble("success_distance_ratio", h.success_distance_ratio);
  h.reversal_step_factor = c.unitDouble("reversal_step_factor", h.reversal_step_factor);
  h.converged_step_m = c.nonNegativeDouble("converged_step_m", h.converged_step_m);
  h.reverse_steps = c.optionalBool("reverse_steps", h.reverse_steps);
  h.step_deflection_m = c.nonNegativeDouble("step_deflection_m", h.step_deflection_m);
  h.success_iterations = c.positiveInt("success_iterations", h.success_iterations);
  h.max_iterations = c.positiveInt("max_iterations", h.max_iterations);
  h.max_avoidance_episodes = c.positiveInt("max_avoidance_episodes", h.max_avoidance_episodes);
  h.settle_s = c.nonNegativeDouble("settle_s", h.settle_s);
  h.snapshot_timeout_s = c.positiveDouble("snapshot_timeout_s", h.snapshot_timeout_s);
  c.finish();
}

HomingControllerOptions parseHomingControllerOptions(const YamlReader& r) {
  HomingControllerOptions o;
  o.method = r.optionalString("method", o.method);
  if (o.method != "warping" && o.method != "min-warping") {
    r.fail("method", "warping or min-warping", "'" + o.method + "'");
  }
  o.control_rate_hz = r.positiveDouble("control_rate_hz", o.control_rate_hz);
  if (r.has("warping")) parseWarpingOptions(r.child("warping"), &o.warping);
  CombinedHomingOptions& h = o.homing;
  if (r.has("homing")) parseCombinedHomingOptions(r.child("homing"), &h);
  if (r.has("move")) parsePolarMoveOptions(r.child("move"), &h.move);
  if (r.has("avoidance")) parseObstacleAvoidanceOptions(r.child("avoidance"), &h.avoidance);
  if (r.has("motion_model")) parseMotionModelSection(r.child("motion_model"), &h.relative_integrator);
  rethrowAsConfigError(r.source(), [&] {
    o.warping.validate();
    h.validate();
  });
  return o;
}

}  // namespace vgn
