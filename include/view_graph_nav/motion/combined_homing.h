// The combined homing scheme of the paper's Fig. 2 (§2, last paragraphs), as a subsumption
// (Brooks 1986): obstacle avoidance first; in open space the robot first follows its metric vector
// from path integration (when one is given), then switches to scene-based homing; the trial is
// aborted when the robot is repeatedly forced to avoid obstacles.
//
// Visual homing loop (notes §1, proposal): stop; take a fresh snapshot (stamped after the robot has
// settled); estimate (α, ψ, ρ) by image warping against the home snapshot; turn by the home direction
// β = α + π − ψ and drive min(max_step, k·ρ*·R) (the polar motion primitive p = (β, d), eq. 1);
// repeat. Success: ρ* = 0 (at most success_distance_ratio) on success_iterations consecutive
// iterations — the paper's p ≈ (ρ, 0) that ends a trial in the region of uncertainty (eq. 6); a
// zero-ρ* iteration does not move, it only takes another fresh snapshot. Optionally (proposal, measured
// in exploration) the steps are damped: a home direction that reverses the previous step's shortens
// the steps (reversal_step_factor), and once they are shorter than converged_step_m the robot stands
// where the home vectors meet, which also ends the trial with success. Without it, a home vector field
// whose sink the fixed steps overshoot keeps the robot turning back and forth on the spot until
// max_iterations. At success the heading
// offset υ (eq. 15) of the current view against the home snapshot is computed. Failure: more than
// max_iterations estimates, max_avoidance_episodes avoidance episodes (the last one is completed
// first, so the robot is left facing open space), no fresh snapshot in time, or an unusable
// snapshot; or cancel().
//
// The controller is step-based and ROS-free: update(t, odom_pose, ir, snapshot) is called from a
// control timer (the homing node) or from the in-process simulation loop (experiments/homing_trial)
// and returns the command to publish. Times and snapshot stamps are on one clock (sim time).
//
// Relative pose change since start (the ΔP_ij of a view-graph edge, DESIGN "Relative pose
// relations"): a PathIntegrator reset at start() and fed the odometry increments. The homing node
// only sees odometry *poses* (nav_msgs/Odometry), so by default the increments are recovered from
// consecutive odometry poses (arcIncrementBetween): the odometry node integrates each encoder reading
// as an exact arc, so between two control ticks the motion is a chain of a few arcs of nearly the
// same curvature and the single-arc increment reproduces it to far below a millimetre; the
// integrator's segment-based covariance (5 cm / 20° segments) does not depend on how finely the
// increments are sliced, so the covariance equals the one a relative integrator fed with the raw
// encoder increments would report. A caller that has the raw increments (in-process) can set
// integrate_odometry_poses = false and feed them with addOdometryIncrement().
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/motion/obstacle_avoidance.h"
#include "view_graph_nav/motion/path_integrator.h"
#include "view_graph_nav/motion/polar_move.h"
#include "view_graph_nav/vision/snapshot.h"
#include "view_graph_nav/vision/warping.h"

namespace vgn {

class YamlReader;  // core/yaml_params.h

// A snapshot with the time it was taken (the renderer's stamp, on the controller's clock).
struct StampedSnapshot {
  double stamp_s = 0.0;
  Snapshot snapshot;
};

struct CombinedHomingOptions {
  ObstacleAvoidanceOptions avoidance;
  PolarMoveOptions move;
  PathIntegratorOptions relative_integrator;  // use the odometry node's motion model
  double landmark_distance_m = 0.5;           // R of the equal-distance assumption: step = k·ρ*·R
  double step_gain = 0.5;                     // k
  double max_step_m = 0.05;
  double success_distance_ratio = 0.0;  // ρ* at or below this counts as "zero"
  int success_iterations = 2;           // consecutive zero-ρ* iterations for success
  int max_iterations = 40;              // estimates; one more is a failure
  // Damped visual steps: a home direction more than 90° from the previous visual step's (odometry
  // frame) means the robot stepped over the point the home vectors lead to; each such reversal
  // multiplies the step length by this factor for the rest of the trial (1: undamped).
  double reversal_step_factor = 1.0;
  // Once the damped step would be shorter than this, the robot stands where the home vectors meet and
  // the trial ends there as a success (0: never; only reached after a reversal).
  double converged_step_m = 0.0;
  // A visual step whose home direction lies behind the robot (more than 90° off its heading) backs up
  // instead of turning round, when the rear sensors see nothing: a robot dithering about the home
  // snapshot's place turns by the deviation from 180° instead of half a turn per step, and the
  // odometry's heading drift, which grows with every radian turned, with it (false: always turn to the
  // home direction, the paper).
  bool reverse_steps = false;
  // The trial's own moves (the metric vector, the visual steps) slide past something seen by the front
  // sensors of one side only, up to this far per move, as move goals do (PolarMoveOptions::
  // max_deflection_m), instead of stopping and handing over to the avoidance layer (0: never, the paper).
  double step_deflection_m = 0.0;
  int max_avoidance_episodes = 3;
  double settle_s = 0.2;                 // after the stop, before a snapshot counts as taken "after stopping"
  double snapshot_timeout_s = 2.0;       // waiting longer than this for a fresh snapshot fails the trial
  bool integrate_odometry_poses = true;  // see the top of this file

  // Throws InvalidArgument naming the first offending field (also of the nested options).
  void validate() const;
};

// Reads a homing section (landmark_distance_m, step_gain, max_step_m, success_distance_ratio,
// success_iterations, max_iterations, reversal_step_factor, converged_step_m, reverse_steps,
// step_deflection_m, max_avoidance_episodes, settle_s, snapshot_timeout_s) over
// *options; refuses other keys.
void parseCombinedHomingOptions(const YamlReader& r, CombinedHomingOptions* options);

// The homing controller as the homing node and the in-process trials configure it (config/homing.yaml).
struct HomingControllerOptions {
  std::string method = "warping";    // "warping" or "min-warping"
  WarpingOptions warping;
  CombinedHomingOptions homing;      // homing.relative_integrator from the motion_model section
  double control_rate_hz = 20.0;     // sim time
};

// Reads method, control_rate_hz and the sections warping, homing, move, avoidance and
// motion_model: {alpha1..alpha4, segment_length_m, segment_angle_deg} (other keys there are ignored, so
// the odometry node's YAML can be loaded into it) of r; other keys of r are the caller's. Validates;
// throws ConfigError "SOURCE: …".
HomingControllerOptions parseHomingControllerOptions(const YamlReader& r);

enum class HomingState { kIdle, kRunning, kSucceeded, kFailed };

enum class HomingFailure {
  kNone,
  kTooManyIterations,
  kRepeatedAvoidance,
  kCancelled,
  kSnapshotTimeout,
  kInvalidSnapshot,
};

enum class HomingPhase {
  kIdle,
  kMetricVector,      // following the path-integration vector
  kAvoiding,          // an obstacle-avoidance episode
  kStopping,          // standing still until settled
  kAwaitingSnapshot,  // waiting for a snapshot stamped after the stop
  kVisualStep,        // executing p = (β, d)
  kFinished,
};

const char* toString(HomingState state);
// The Home action's reason strings: "" (kNone), too_many_iterations, repeated_avoidance, cancelled,
// snapshot_timeout, invalid_snapshot.
const char* toString(HomingFailure reason);
const char* toString(HomingPhase phase);

struct HomingStatus {
  HomingState state = HomingState::kIdle;
  HomingFailure reason = HomingFailure::kNone;
  std::string message;  // one line, for logs and the action result
  HomingPhase phase = HomingPhase::kIdle;
  int iterations = 0;         // warping estimates so far
  int zero_ratio_streak = 0;  // consecutive estimates with ρ* = 0
  int reversals = 0;          // visual steps opposite to the previous one (reversal_step_factor)
  double step_scale = 1.0;    // reversal_step_factor^reversals
  bool converged = false;     // succeeded by converged_step_m, not by ρ* = 0
  int avoidance_episodes = 0;
  bool has_estimate = false;
  HomingEstimate last_estimate;  // of the latest iteration
  double last_similarity = 0.0;  // last_estimate.similarity (0 before the first estimate)
  // The similarity of the latest estimate's view to the target; NaN before the first estimate.
  double similarity() const { return has_estimate ? last_similarity : std::numeric_limits<double>::quiet_NaN(); }
  // The current home vector in the robot frame at the time it was computed: in the metric phase the
  // bearing and distance of the metric goal, in the visual phase (β, ρ*·R).
  PolarMotion home_vector;
  // Relative path integrator since start(): pose change (start frame) and its covariance.
  Pose2 pose_change;
  Eigen::Matrix3d pose_change_covariance = Eigen::Matrix3d::Zero();
  bool has_heading_offset = false;
  double heading_offset_rad = 0.0;  // υ (eq. 15), at success
  double started_s = 0.0;
  double finished_s = 0.0;
};

// The body increment (arc) that takes `from` to `to`: dθ = wrap(θ_to − θ_from), ds the signed arc
// length whose chord is the displacement (exact when the motion was one circular arc, see the top).
BodyIncrement arcIncrementBetween(const Pose2& from, const Pose2& to);

class CombinedHoming {
 public:
  // `sensors`: the IR layout (config/robot.yaml); `homing`: the snapshot homing method (shared, e.g.
  // one ImageWarping with precomputed tables for many trials); `seed`: the avoidance's random
  // durations and tie-breaks. Throws InvalidArgument on invalid options, no sensors or no method.
  CombinedHoming(const std::vector<IrSensorPlacement>& sensors, std::shared_ptr<const SnapshotHoming> homing,
                 const CombinedHomingOptions& options, std::uint64_t seed);

  // Starts a trial at time t_s towards `home` (the snapshot recorded at the goal). With a metric goal
  // (odometry frame, e.g. the Home action's metric_target) the robot first drives there on odometry.
  // Resets the relative integrator, the iteration and avoidance counters. Throws InvalidArgument on an
  // invalid snapshot, non-finite pose or goal. Restarting while running abandons the running trial.
  void start(double t_s, const Pose2& odom_pose, const Snapshot& home,
             const std::optional<Eigen::Vector2d>& metric_goal_odom = std::nullopt);
  // The same with the metric vector as the paper's egocentric polar vector p = (turn, distance) from
  // the start pose: the goal is odom_pose ⊕ p (eq. 3).
  void startWithVector(double t_s, const Pose2& odom_pose, const Snapshot& home,
                       const PolarMotion& metric_vector);

  // One control step. `snapshot` is the latest snapshot received (or null); only one stamped at or
  // after snapshotWantedAfter_s() (and newer than the last one used) is used. Returns the command;
  // zero when not running. Throws InvalidArgument on non-finite input or IR readings that do not
  // match the sensors (state unchanged).
  VelocityCommand update(double t_s, const Pose2& odom_pose, const IrReadings& ir,
                         const StampedSnapshot* snapshot);

  // Ends a running trial as failed (cancelled); no effect otherwise.
  void cancel(double t_s);
  // Feeds the relative integrator (when integrate_odometry_poses is false). Throws InvalidArgument on
  // a non-finite increment; ignored when not running.
  void addOdometryIncrement(const BodyIncrement& increment);

  // Whether the controller is waiting for a snapshot (the in-process trial renders on demand).
  bool wantsSnapshot() const { return status_.phase == HomingPhase::kAwaitingSnapshot; }
  // The earliest acceptable stamp while waiting.
  double snapshotWantedAfter_s() const { return snapshot_after_s_; }

  bool running() const { return status_.state == HomingState::kRunning; }
  bool finished() const {
    return status_.state == HomingState::kSucceeded || status_.state == HomingState::kFailed;
  }
  const HomingStatus& status() const { return status_; }
  const ObstacleAvoidance& avoidance() const { return avoidance_; }
  const PolarMove& move() const { return move_; }
  const CombinedHomingOptions& options() const { return options_; }

 private:
  void enterStopping(double t_s);
  void startAvoidance(double t_s, const IrReadings& ir);
  // After a move_.update() of the metric vector or a visual step: a finished step stops to look again
  // (also a reverse step the rear sensors stopped), a blocked or timed-out move hands over to the
  // avoidance layer, a running one passes `command` on.
  VelocityCommand afterMoveUpdate(double t_s, const IrReadings& ir, VelocityCommand command);
  VelocityCommand processSnapshot(double t_s, const Pose2& odom_pose, const IrReadings& ir,
                                  const StampedSnapshot& snapshot);
  void succeed(double t_s, const Snapshot& current);
  void fail(double t_s, HomingFailure reason, const std::string& message);
  void refreshPoseChange();

  CombinedHomingOptions options_;
  std::shared_ptr<const SnapshotHoming> homing_;
  ObstacleAvoidance avoidance_;
  PolarMove move_;
  PathIntegrator relative_;
  HomingStatus status_;
  Snapshot home_;
  std::optional<Eigen::Vector2d> metric_goal_;
  bool resume_metric_ = false;  // after avoidance: back to the metric vector (else: visual loop)
  Pose2 last_odom_;
  double stop_s_ = 0.0;
  double snapshot_after_s_ = 0.0;
  double awaiting_since_s_ = 0.0;
  double last_used_stamp_s_ = 0.0;
  bool has_used_snapshot_ = false;
  bool has_last_step_ = false;        // a visual step since start or the last avoidance episode
  double last_step_direction_ = 0.0;  // its direction in the odometry frame
};

}  // namespace vgn
