// The paper's motion primitive (eq. 1, eq. 3): an egocentric polar vector p = (turn, distance),
// executed closed-loop on odometry — turn in place to the target heading θ₀ + turn, then drive the
// distance along that heading, stopping early when an obstacle shows up ahead (and saying so).
//
// Turning uses a proportional law with a floor speed (so the last degree does not creep) and ends
// within heading_tolerance_rad. Driving follows the straight line from the start position along the
// target heading: the progress is the projection of the odometry position onto that line, the
// heading is steered to a carrot lookahead_m ahead on the line (which also removes lateral drift),
// and the speed ramps down over the last centimetres. A move that does not finish within a timeout
// derived from its size (e.g. wheels slipping on an obstacle the IR cannot see) ends as timed out.
#pragma once

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/motion/obstacle_avoidance.h"

namespace vgn {

class YamlReader;  // core/yaml_params.h

struct PolarMoveOptions {
  double max_turn_speed_rad_per_s = 1.5;
  double min_turn_speed_rad_per_s = 0.15;
  double turn_gain_per_s = 4.0;  // ω = gain · heading error, clamped to [min, max]
  double heading_tolerance_rad = degToRad(1.0);
  double drive_speed_m_per_s = 0.04;  // the Khepera's cruising speed
  double min_drive_speed_m_per_s = 0.008;
  double drive_gain_per_s = 3.0;  // v = gain · remaining distance, clamped to [min, max]
  double steer_gain_per_s = 3.0;  // ω = gain · (bearing of the carrot − heading)
  double lookahead_m = 0.03;
  double distance_tolerance_m = 0.002;
  double obstacle_threshold = 150.0;  // raw IR counts in a front sector that stop the drive
  double timeout_factor = 2.5;        // timeout = factor · nominal duration + timeout_margin_s
  double timeout_margin_s = 3.0;
  // > 0: while driving, an obstacle that only the front sensors of one flank see (bearing at least
  // deflection_centre_half_width_rad off the heading, inside the front sector) shifts the line away from
  // it instead of ending the move as blocked, at the drive speed and up to this far in all (the robot
  // follows the line with the steering's lag, so it moves aside by less); the sensors looking ahead,
  // both flanks at once or the budget spent still block. A leg aimed just beside an opening slides into
  // it (0: off, the paper: any front reading blocks).
  double max_deflection_m = 0.0;
  double deflection_centre_half_width_rad = degToRad(20.0);

  // Throws InvalidArgument naming the first offending field.
  void validate() const;
};

// Reads a move section (drive_speed_m_per_s, max_turn_speed_rad_per_s, obstacle_threshold,
// max_deflection_m) over *options; refuses other keys.
void parsePolarMoveOptions(const YamlReader& r, PolarMoveOptions* options);

enum class PolarMoveStatus {
  kIdle,  // never started, or cancelled
  kTurning,
  kDriving,
  kDone,      // reached the target within the tolerances
  kBlocked,   // stopped early: an obstacle ahead while driving
  kTimedOut,  // did not finish in time
};

const char* toString(PolarMoveStatus status);

// Empty when a move goal is acceptable, else why not: turn finite with |turn| <= kMaxAngleRad (then
// wrapped to (-π, π]; core/physical_limits.h), distance finite in [0, kMaxCoordinateM].
std::string polarMotionProblem(const PolarMotion& motion);

class PolarMove {
 public:
  // `sectors` tells which IR readings look ahead. Throws InvalidArgument on invalid options.
  PolarMove(const IrSectors& sectors, const PolarMoveOptions& options);

  // Starts the move p = (turn, distance) from the odometry pose at time t_s. Throws InvalidArgument
  // for a non-finite motion or pose, or a negative distance. `reverse`: after the turn the robot
  // backs the distance along the line behind it (the target heading unchanged), and the rear
  // sensors, not the front ones, stop it; no deflection.
  void start(double t_s, const Pose2& odom_pose, const PolarMotion& motion, bool reverse = false);
  // Starts the move that reaches `goal_odom` (odometry frame): turn to its bearing, drive its distance.
  void startTowards(double t_s, const Pose2& odom_pose, const Eigen::Vector2d& goal_odom);
  // One control step: the command for the latest odometry pose and IR readings. Zero once finished.
  // Throws InvalidArgument on non-finite input or readings that do not match the sensors.
  VelocityCommand update(double t_s, const Pose2& odom_pose, const IrReadings& ir);
  // Stops the move (status kIdle, zero commands).
  void cancel() { status_ = PolarMoveStatus::kIdle; }

  PolarMoveStatus status() const { return status_; }
  bool running() const {
    return status_ == PolarMoveStatus::kTurning || status_ == PolarMoveStatus::kDriving;
  }
  bool finished() const {
    return status_ == PolarMoveStatus::kDone || status_ == PolarMoveStatus::kBlocked ||
           status_ == PolarMoveStatus::kTimedOut;
  }
  // The commanded motion and its target (odometry frame: goal position, target heading).
  PolarMotion motion() const { return motion_; }
  bool reverse() const { return reverse_; }
  Pose2 target() const { return target_; }
  // Distance covered along the line so far (may exceed the commanded distance by the overshoot), and
  // what is left of the commanded distance (the Move action's feedback).
  double progress_m() const { return progress_m_; }
  double remaining_m() const { return motion_.distance_m - progress_m_; }
  double timeout_s() const { return timeout_s_; }
  // How far the line has been shifted aside so far (max_deflection_m), in all.
  double deflected_m() const { return deflected_m_; }
  // Where the move's time went, for the diagnosis of one that timed out: control steps so far, the
  // longest time between two of them (or from the start to the first), and how long the turn took
  // (until the heading was within tolerance; so far, while still turning).
  int updates() const { return updates_; }
  double longest_update_gap_s() const { return longest_update_gap_s_; }
  double turn_duration_s() const { return turn_duration_s_; }

  const PolarMoveOptions& options() const { return options_; }

 private:
  IrSectors sectors_;
  PolarMoveOptions options_;
  PolarMoveStatus status_ = PolarMoveStatus::kIdle;
  PolarMotion motion_;
  bool reverse_ = false;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();  // start position of the line (odometry frame)
  Pose2 target_;
  double start_s_ = 0.0;
  double timeout_s_ = 0.0;
  double progress_m_ = 0.0;
  double deflected_m_ = 0.0;
  double last_update_s_ = 0.0;
  int updates_ = 0;
  double longest_update_gap_s_ = 0.0;
  double turn_duration_s_ = 0.0;

  // Whether an obstacle ahead can be passed by shifting the line: +1 away from one on the left flank
  // (to the right), -1 away from the right flank, 0 when it blocks.
  int deflectionSide(const IrReadings& ir) const;
};

}  // namespace vgn
