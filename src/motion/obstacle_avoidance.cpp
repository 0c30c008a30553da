#include "view_graph_nav/motion/obstacle_avoidance.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/core/validation.h"

namespace vgn {

namespace {

// Bits of the lookup key.
constexpr int kFrontLeftBit = 1;
constexpr int kFrontRightBit = 2;
constexpr int kLeftBit = 4;
constexpr int kRightBit = 8;

// The lookup table (paper §2): active sectors → predefined motor response. Without an active front
// sector there is nothing to avoid; otherwise turn away from the side with more active sectors, and
// decide by the readings when both sides are equally blocked.
constexpr AvoidanceResponse kResponseTable[16] = {
    /* ----  */ AvoidanceResponse::kNone,
    /* FL    */ AvoidanceResponse::kTurnRight,
    /* FR    */ AvoidanceResponse::kTurnLeft,
    /* FL FR */ AvoidanceResponse::kTurnAway,
    /* L     */ AvoidanceResponse::kNone,
    /* FL L  */ AvoidanceResponse::kTurnRight,
    /* FR L  */ AvoidanceResponse::kTurnAway,
    /* FL FR L */ AvoidanceResponse::kTurnRight,
    /* R     */ AvoidanceResponse::kNone,
    /* FL R  */ AvoidanceResponse::kTurnAway,
    /* FR R  */ AvoidanceResponse::kTurnLeft,
    /* FL FR R */ AvoidanceResponse::kTurnLeft,
    /* L R   */ AvoidanceResponse::kNone,
    /* FL L R */ AvoidanceResponse::kTurnRight,
    /* FR L R */ AvoidanceResponse::kTurnLeft,
    /* all   */ AvoidanceResponse::kTurnAway,
};

// Side sums closer than this fraction of their total count as a tie (drawn at random).
constexpr double kTieFraction = 0.1;

}  // namespace

const char* toString(AvoidanceResponse response) {
  switch (response) {
    case AvoidanceResponse::kNone: return "none";
    case AvoidanceResponse::kTurnLeft: return "turn_left";
    case AvoidanceResponse::kTurnRight: return "turn_right";
    case AvoidanceResponse::kTurnAway: return "turn_away";
  }
  return "unknown";
}

void ObstacleAvoidanceOptions::validate() const {
  requirePositive("ObstacleAvoidanceOptions", "trigger_threshold", trigger_threshold);
  requireNonNegative("ObstacleAvoidanceOptions", "clear_threshold", clear_threshold);
  requireAtMost("ObstacleAvoidanceOptions", "clear_threshold", clear_threshold, "trigger_threshold",
                trigger_threshold);
  requirePositive("ObstacleAvoidanceOptions", "front_half_width_rad", front_half_width_rad);
  requirePositive("ObstacleAvoidanceOptions", "rear_half_width_rad", rear_half_width_rad);
  if (front_half_width_rad + rear_half_width_rad > kPi) {
    throw InvalidArgument(
        "ObstacleAvoidanceOptions: front_half_width_rad + rear_half_width_rad: expected at most "
        "pi (the sectors would overlap), got " +
        formatNumber(front_half_width_rad + rear_half_width_rad));
  }
  requirePositive("ObstacleAvoidanceOptions", "back_off_speed_m_per_s", back_off_speed_m_per_s);
  requireNonNegative("ObstacleAvoidanceOptions", "back_off_s", back_off_s);
  requirePositive("ObstacleAvoidanceOptions", "turn_speed_rad_per_s", turn_speed_rad_per_s);
  requirePositive("ObstacleAvoidanceOptions", "max_turn_s", max_turn_s);
  requireNonNegative("ObstacleAvoidanceOptions", "extra_turn_min_s", extra_turn_min_s);
  requireNonNegative("ObstacleAvoidanceOptions", "extra_turn_max_s", extra_turn_max_s);
  requireAtLeast("ObstacleAvoidanceOptions", "extra_turn_max_s", extra_turn_max_s, "extra_turn_min_s",
                 extra_turn_min_s);
}

IrSectors::IrSectors(const std::vector<IrSensorPlacement>& sensors, double front_half_width_rad,
                     double rear_half_width_rad) {
  if (sensors.empty()) throw InvalidArgument("IrSectors: expected at least one IR sensor, got none");
  if (!std::isfinite(front_half_width_rad) || front_half_width_rad <= 0.0 ||
      !std::isfinite(rear_half_width_rad) || rear_half_width_rad <= 0.0 ||
      front_half_width_rad + rear_half_width_rad > kPi) {
    throw InvalidArgument(
        "IrSectors: expected positive front and rear half widths summing to at most pi, got " +
        formatNumber(front_half_width_rad) + " and " + formatNumber(rear_half_width_rad));
  }
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const IrSensorPlacement& s = sensors[i];
    if (!std::isfinite(s.x_m) || !std::isfinite(s.y_m) || !std::isfinite(s.bearing_rad)) {
      throw InvalidArgument("IrSectors: sensors[" + std::to_string(i) + "]: expected a finite placement");
    }
    const double b = wrapAngle(s.bearing_rad);
    const double abs_b = std::abs(b);
    IrSector sector;
    if (abs_b < front_half_width_rad) {
      // A sensor looking straight ahead belongs to the side it sits on.
      const bool left = abs_b > 1e-9 ? b > 0.0 : s.y_m >= 0.0;
      sector = left ? IrSector::kFrontLeft : IrSector::kFrontRight;
    } else if (abs_b > kPi - rear_half_width_rad) {
      sector = IrSector::kRear;
    } else {
      sector = b > 0.0 ? IrSector::kLeft : IrSector::kRight;
    }
    sector_of_.push_back(sector);
    bearing_of_.push_back(b);
  }
}

void IrSectors::checkSize(const IrReadings& ir) const {
  if (ir.size() != sector_of_.size()) {
    throw InvalidArgument("IrSectors: expected " + std::to_string(sector_of_.size()) +
                          " IR readings (one per sensor), got " + std::to_string(ir.size()));
  }
}

double IrSectors::maxIn(const IrReadings& ir, IrSector sector) const {
  checkSize(ir);
  double best = 0.0;
  for (std::size_t i = 0; i < ir.size(); ++i) {
    if (sector_of_[i] == sector) best = std::max(best, static_cast<double>(ir[i]));
  }
  return best;
}

double IrSectors::maxFront(const IrReadings& ir) const {
  return std::max(maxIn(ir, IrSector::kFrontLeft), maxIn(ir, IrSector::kFrontRight));
}

double IrSectors::sideSum(const IrReadings& ir, bool left) const {
  checkSize(ir);
  double sum = 0.0;
  for (std::size_t i = 0; i < ir.size(); ++i) {
    const IrSector s = sector_of_[i];
    const bool is_left = s == IrSector::kFrontLeft || s == IrSector::kLeft;
    const bool is_right = s == IrSector::kFrontRight || s == IrSector::kRight;
    if ((left && is_left) || (!left && is_right)) sum += ir[i];
  }
  return sum;
}

bool IrSectors::obstacleAhead(const IrReadings& ir, double threshold) const {
  return maxFront(ir) > threshold;
}

bool IrSectors::obstacleBehind(const IrReadings& ir, double threshold) const {
  return maxIn(ir, IrSector::kRear) > threshold;
}

ObstacleAvoidance::ObstacleAvoidance(const std::vector<IrSensorPlacement>& sensors,
                                     const ObstacleAvoidanceOptions& options, std::uint64_t seed)
    : options_((options.validate(), options)),
      sectors_(sensors, options.front_half_width_rad, options.rear_half_width_rad),
      rng_(seed) {}

bool ObstacleAvoidance::sectorActive(const IrReadings& ir, IrSector sector) const {
  return sectors_.maxIn(ir, sector) > options_.trigger_threshold;
}

bool ObstacleAvoidance::wouldCollide(const IrReadings& ir, const VelocityCommand& command) const {
  sectors_.checkSize(ir);
  if (command.v_m_per_s > 0.0) return sectors_.obstacleAhead(ir, options_.trigger_threshold);
  if (command.v_m_per_s < 0.0) return sectors_.obstacleBehind(ir, options_.trigger_threshold);
  return false;
}

AvoidanceResponse ObstacleAvoidance::lookup(const IrReadings& ir) const {
  sectors_.checkSize(ir);
  int key = 0;
  if (sectorActive(ir, IrSector::kFrontLeft)) key |= kFrontLeftBit;
  if (sectorActive(ir, IrSector::kFrontRight)) key |= kFrontRightBit;
  if (sectorActive(ir, IrSector::kLeft)) key |= kLeftBit;
  if (sectorActive(ir, IrSector::kRight)) key |= kRightBit;
  return kResponseTable[key];
}

void ObstacleAvoidance::begin(double t_s, const IrReadings& ir) {
  sectors_.checkSize(ir);
  if (!std::isfinite(t_s)) throw InvalidArgument("ObstacleAvoidance::begin: expected a finite time");
  AvoidanceResponse response = lookup(ir);
  if (response == AvoidanceResponse::kNone || response == AvoidanceResponse::kTurnAway) {
    // Forced without a front obstacle (e.g. a blocked move seen by a stricter threshold), or both
    // sides blocked: away from the side with the higher summed readings, a tie at random.
    const double left = sectors_.sideSum(ir, true);
    const double right = sectors_.sideSum(ir, false);
    if (std::abs(left - right) <= kTieFraction * (left + right)) {
      response = rng_.uniformInt(0, 1) == 0 ? AvoidanceResponse::kTurnLeft : AvoidanceResponse::kTurnRight;
    } else {
      response = left > right ? AvoidanceResponse::kTurnRight : AvoidanceResponse::kTurnLeft;
    }
  }
  turn_sign_ = response == AvoidanceResponse::kTurnLeft ? 1 : -1;
  extra_turn_s_ = options_.extra_turn_min_s == options_.extra_turn_max_s
                      ? options_.extra_turn_min_s
                      : rng_.uniform(options_.extra_turn_min_s, options_.extra_turn_max_s);
  const bool front_blocked = sectors_.obstacleAhead(ir, options_.trigger_threshold);
  phase_ = front_blocked && options_.back_off_s > 0.0 ? Phase::kBackOff : Phase::kTurn;
  episode_start_s_ = phase_start_s_ = t_s;
  ++episodes_;
}

void ObstacleAvoidance::finish(double t_s) {
  last_duration_s_ = t_s - episode_start_s_;
  phase_ = Phase::kIdle;
}

VelocityCommand ObstacleAvoidance::update(double t_s, const IrReadings& ir) {
  sectors_.checkSize(ir);
  if (!std::isfinite(t_s)) throw InvalidArgument("ObstacleAvoidance::update: expected a finite time");
  const VelocityCommand turn{0.0, turn_sign_ * options_.turn_speed_rad_per_s};
  // The phases fall through within one call, so that a finished phase never costs a control tick.
  if (phase_ == Phase::kBackOff) {
    if (t_s - phase_start_s_ < options_.back_off_s && !sectorActive(ir, IrSector::kRear)) {
      return {-options_.back_off_speed_m_per_s, 0.0};
    }
    phase_ = Phase::kTurn;
    phase_start_s_ = t_s;
  }
  if (phase_ == Phase::kTurn) {
    const bool open_space = sectors_.maxFront(ir) < options_.clear_threshold;
    if (t_s - phase_start_s_ < options_.max_turn_s && !open_space) return turn;
    phase_ = Phase::kExtraTurn;
    phase_start_s_ = t_s;
  }
  if (phase_ == Phase::kExtraTurn) {
    if (t_s - phase_start_s_ < extra_turn_s_) return turn;
    finish(t_s);
  }
  return {};
}

VelocityCommand ObstacleAvoidance::subsume(double t_s, const IrReadings& ir,
                                           const VelocityCommand& intended) {
  if (active()) return update(t_s, ir);
  if (wouldCollide(ir, intended)) {
    begin(t_s, ir);
    return update(t_s, ir);
  }
  return intended;
}

void ObstacleAvoidance::abort() { phase_ = Phase::kIdle; }

void parseObstacleAvoidanceOptions(const YamlReader& a, ObstacleAvoidanceOptions* options) {
  options->trigger_threshold = a.positiveDouble("trigger_threshold", options->trigger_threshold);
  options->clear_threshold = a.positiveDouble("clear_threshold", options->clear_threshold);
  a.finish();
}

}  // namespace vgn
