#include "view_graph_nav/motion/polar_move.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/physical_limits.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/core/validation.h"

namespace vgn {

namespace {

bool finitePose(const Pose2& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta); }

// sign(e) · clamp(gain · |e|, lo, hi)
double clampedProportional(double error, double gain, double lo, double hi) {
  const double magnitude = std::clamp(gain * std::abs(error), lo, hi);
  return error >= 0.0 ? magnitude : -magnitude;
}

}  // namespace

const char* toString(PolarMoveStatus status) {
  switch (status) {
    case PolarMoveStatus::kIdle: return "idle";
    case PolarMoveStatus::kTurning: return "turning";
    case PolarMoveStatus::kDriving: return "driving";
    case PolarMoveStatus::kDone: return "done";
    case PolarMoveStatus::kBlocked: return "blocked";
    case PolarMoveStatus::kTimedOut: return "timed_out";
  }
  return "unknown";
}

void PolarMoveOptions::validate() const {
  requirePositive("PolarMoveOptions", "max_turn_speed_rad_per_s", max_turn_speed_rad_per_s);
  requirePositive("PolarMoveOptions", "min_turn_speed_rad_per_s", min_turn_speed_rad_per_s);
  requireAtMost("PolarMoveOptions", "min_turn_speed_rad_per_s", min_turn_speed_rad_per_s,
                "max_turn_speed_rad_per_s", max_turn_speed_rad_per_s);
  requirePositive("PolarMoveOptions", "turn_gain_per_s", turn_gain_per_s);
  requirePositive("PolarMoveOptions", "heading_tolerance_rad", heading_tolerance_rad);
  requirePositive("PolarMoveOptions", "drive_speed_m_per_s", drive_speed_m_per_s);
  requirePositive("PolarMoveOptions", "min_drive_speed_m_per_s", min_drive_speed_m_per_s);
  requireAtMost("PolarMoveOptions", "min_drive_speed_m_per_s", min_drive_speed_m_per_s, "drive_speed_m_per_s",
                drive_speed_m_per_s);
  requirePositive("PolarMoveOptions", "drive_gain_per_s", drive_gain_per_s);
  requireNonNegative("PolarMoveOptions", "steer_gain_per_s", steer_gain_per_s);
  requirePositive("PolarMoveOptions", "lookahead_m", lookahead_m);
  requirePositive("PolarMoveOptions", "distance_tolerance_m", distance_tolerance_m);
  requirePositive("PolarMoveOptions", "obstacle_threshold", obstacle_threshold);
  requirePositive("PolarMoveOptions", "timeout_factor", timeout_factor);
  requireNonNegative("PolarMoveOptions", "timeout_margin_s", timeout_margin_s);
  requireNonNegative("PolarMoveOptions", "max_deflection_m", max_deflection_m);
  requirePositive("PolarMoveOptions", "deflection_centre_half_width_rad", deflection_centre_half_width_rad);
}

PolarMove::PolarMove(const IrSectors& sectors, const PolarMoveOptions& options)
    : sectors_(sectors), options_((options.validate(), options)) {}

std::string polarMotionProblem(const PolarMotion& motion) {
  const std::string turn = angleProblem(motion.turn_rad);
  if (!turn.empty()) return "turn_rad: " + turn;
  if (!std::isfinite(motion.distance_m) || motion.distance_m < 0.0 || motion.distance_m > kMaxCoordinateM) {
    return "distance_m: expected a finite number in [0, " + formatNumber(kMaxCoordinateM) + "] m, got " +
           formatNumber(motion.distance_m);
  }
  return "";
}

void PolarMove::start(double t_s, const Pose2& odom_pose, const PolarMotion& motion, bool reverse) {
  if (!std::isfinite(t_s) || !finitePose(odom_pose)) {
    throw InvalidArgument("PolarMove::start: expected a finite time and odometry pose");
  }
  if (!std::isfinite(motion.turn_rad) || !std::isfinite(motion.distance_m) || motion.distance_m < 0.0) {
    throw InvalidArgument("PolarMove::start: expected a finite turn and a non-negative distance, got (" +
                          formatNumber(motion.turn_rad) + ", " + formatNumber(motion.distance_m) + ")");
  }
  const std::string why = polarMotionProblem(motion);
  if (!why.empty()) throw InvalidArgument("PolarMove::start: " + why);
  motion_ = {wrapAngle(motion.turn_rad), motion.distance_m};
  reverse_ = reverse;
  origin_ = odom_pose.position();
  // Eq. 3 (corrected): the goal is P ⊕ p; backing up, the goal lies behind the turned robot.
  target_ = applyMotion(odom_pose, motion);
  if (reverse_) target_ = {2.0 * origin_.x() - target_.x, 2.0 * origin_.y() - target_.y, target_.theta};
  start_s_ = last_update_s_ = t_s;
  progress_m_ = 0.0;
  deflected_m_ = 0.0;
  updates_ = 0;
  longest_update_gap_s_ = turn_duration_s_ = 0.0;
  const double nominal_s = std::abs(wrapAngle(motion.turn_rad)) / options_.max_turn_speed_rad_per_s +
                           motion.distance_m / options_.drive_speed_m_per_s;
  timeout_s_ = options_.timeout_factor * nominal_s + options_.timeout_margin_s;
  status_ = PolarMoveStatus::kTurning;
}

void PolarMove::startTowards(double t_s, const Pose2& odom_pose, const Eigen::Vector2d& goal_odom) {
  if (!goal_odom.allFinite()) throw InvalidArgument("PolarMove::startTowards: expected a finite goal");
  const Eigen::Vector2d delta = goal_odom - odom_pose.position();
  PolarMotion motion;
  motion.distance_m = delta.norm();
  motion.turn_rad =
      motion.distance_m > 0.0 ? wrapAngle(std::atan2(delta.y(), delta.x()) - odom_pose.theta) : 0.0;
  start(t_s, odom_pose, motion);
}

VelocityCommand PolarMove::update(double t_s, const Pose2& odom_pose, const IrReadings& ir) {
  if (!std::isfinite(t_s) || !finitePose(odom_pose)) {
    throw InvalidArgument("PolarMove::update: expected a finite time and odometry pose");
  }
  sectors_.checkSize(ir);
  if (!running()) return {};
  const double dt = std::max(0.0, t_s - last_update_s_);  // since the last update of this move
  last_update_s_ = t_s;
  ++updates_;
  longest_update_gap_s_ = std::max(longest_update_gap_s_, dt);
  if (t_s - start_s_ > timeout_s_) {
    status_ = PolarMoveStatus::kTimedOut;
    return {};
  }
  if (status_ == PolarMoveStatus::kTurning) {
    turn_duration_s_ = t_s - start_s_;
    const double error = wrapAngle(target_.theta - odom_pose.theta);
    if (std::abs(error) > options_.heading_tolerance_rad) {
      return {0.0, clampedProportional(error, options_.turn_gain_per_s, options_.min_turn_speed_rad_per_s,
                                       options_.max_turn_speed_rad_per_s)};
    }
    status_ = PolarMoveStatus::kDriving;
  }
  // Driving along the line origin + s·u, u the unit vector of the target heading (of the opposite
  // direction when backing up, the robot's rear leading).
  const double travel_heading = reverse_ ? wrapAngle(target_.theta + kPi) : target_.theta;
  const Eigen::Vector2d u(std::cos(travel_heading), std::sin(travel_heading));
  progress_m_ = (odom_pose.position() - origin_).dot(u);
  const double remaining = motion_.distance_m - progress_m_;
  if (remaining <= options_.distance_tolerance_m) {
    status_ = PolarMoveStatus::kDone;
    return {};
  }
  if (reverse_ ? sectors_.obstacleBehind(ir, options_.obstacle_threshold)
               : sectors_.obstacleAhead(ir, options_.obstacle_threshold)) {
    const double budget = reverse_ ? 0.0 : options_.max_deflection_m - deflected_m_;  // none when off (0)
    const int side = budget > 0.0 ? deflectionSide(ir) : 0;
    if (side == 0) {
      status_ = PolarMoveStatus::kBlocked;
      return {};
    }
    // Shift the line to the right (side +1) or left, as far as the drive speed goes in this step.
    const double shift = std::min(budget, options_.drive_speed_m_per_s * dt);
    origin_ -= static_cast<double>(side) * shift * Eigen::Vector2d(-u.y(), u.x());
    deflected_m_ += shift;
  }
  const Eigen::Vector2d carrot = origin_ + (progress_m_ + options_.lookahead_m) * u;
  const Eigen::Vector2d to_carrot = carrot - odom_pose.position();
  // The leading end (the rear when backing up) is steered to the carrot: turning the body turns it
  // the same way.
  const double leading = reverse_ ? wrapAngle(odom_pose.theta + kPi) : odom_pose.theta;
  const double steer_error = wrapAngle(std::atan2(to_carrot.y(), to_carrot.x()) - leading);
  const double speed = std::clamp(options_.drive_gain_per_s * remaining, options_.min_drive_speed_m_per_s,
                                  options_.drive_speed_m_per_s);
  const double v = reverse_ ? -speed : speed;
  const double omega = std::clamp(options_.steer_gain_per_s * steer_error, -options_.max_turn_speed_rad_per_s,
                                  options_.max_turn_speed_rad_per_s);
  return {v, omega};
}

int PolarMove::deflectionSide(const IrReadings& ir) const {
  bool left = false, right = false;
  for (std::size_t i = 0; i < ir.size(); ++i) {
    if (ir[i] <= options_.obstacle_threshold) continue;
    const IrSector sector = sectors_.sectorOf(i);
    if (sector != IrSector::kFrontLeft && sector != IrSector::kFrontRight) continue;
    const double b = sectors_.bearingOf(i);
    if (std::abs(b) < options_.deflection_centre_half_width_rad) return 0;  // straight ahead: blocked
    (b > 0.0 ? left : right) = true;
  }
  if (left == right) return 0;  // both flanks (too narrow), or nothing in front
  return left ? 1 : -1;
}

void parsePolarMoveOptions(const YamlReader& m, PolarMoveOptions* options) {
  options->drive_speed_m_per_s = m.positiveDouble("drive_speed_m_per_s", options->drive_speed_m_per_s);
  options->max_turn_speed_rad_per_s = m.positiveDouble("max_turn_speed_rad_per_s", options->max_turn_speed_rad_per_s);
  options->obstacle_threshold = m.positiveDouble("obstacle_threshold", options->obstacle_threshold);
  options->max_deflection_m = m.nonNegativeDouble("max_deflection_m", options->max_deflection_m);
  m.finish();
}

}  // namespace vgn
