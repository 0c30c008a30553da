// Reactive obstacle avoidance (paper §2, "Obstacle Avoidance"): a hard-wired lookup from the pattern of
// active IR sensors to predefined motor responses, comparable to a Braitenberg vehicle. A response
// turns the robot in place until it faces open space (after a short back-off when something is right
// in front), so the robot does not move far from the collision point; the turn continues for a
// randomised extra duration so that repeated encounters with the same obstacle end in different
// headings (no deadlock). It is the top layer of the combined homing scheme's subsumption (Fig. 2).
//
// The sensors are described by their placement in base_link (config/robot.yaml, ir.sensors; the order
// of the readings). Each sensor is assigned to one sector by its bearing and lateral offset:
//   front-left  / front-right: |bearing| < front_half_width (the two 0° sensors by the sign of y)
//   left / right:              front_half_width <= |bearing| <= 180° − rear_half_width
//   rear:                      |bearing| > 180° − rear_half_width
// A sector is active when one of its sensors reads more than trigger_threshold.
#pragma once

#include <cstdint>
#include <vector>

#include "view_graph_nav/core/random.h"
#include "view_graph_nav/robot/robot_description.h"

namespace vgn {

class YamlReader;  // core/yaml_params.h

// A body twist command (REP-103: v forward, omega counter-clockwise). What every motion layer
// returns and what the homing node publishes on cmd_vel.
struct VelocityCommand {
  double v_m_per_s = 0.0;
  double omega_rad_per_s = 0.0;
};

// Raw 10-bit readings in the order of the sensor placements.
using IrReadings = std::vector<std::uint16_t>;

// The IR sensors grouped into sectors (see the top of this file); shared by the avoidance and by the
// motion primitives that stop on an obstacle.
enum class IrSector { kFrontLeft, kFrontRight, kLeft, kRight, kRear };

class IrSectors {
 public:
  // Throws InvalidArgument when `sensors` is empty, a placement is not finite or the half widths are
  // not positive or overlap (front + rear > π).
  IrSectors(const std::vector<IrSensorPlacement>& sensors, double front_half_width_rad = degToRad(60.0),
            double rear_half_width_rad = degToRad(45.0));

  std::size_t size() const { return sector_of_.size(); }
  IrSector sectorOf(std::size_t sensor) const { return sector_of_.at(sensor); }
  // The sensor's bearing in base_link, wrapped to (-π, π].
  double bearingOf(std::size_t sensor) const { return bearing_of_.at(sensor); }
  // Throws InvalidArgument when the readings do not match the sensor count.
  void checkSize(const IrReadings& ir) const;
  // The highest reading in a sector (0 when it has no sensor).
  double maxIn(const IrReadings& ir, IrSector sector) const;
  double maxFront(const IrReadings& ir) const;
  // Sum of the readings on one side (the front and side sector of that side).
  double sideSum(const IrReadings& ir, bool left) const;
  // Whether a front (or the rear) sector reads more than `threshold`.
  bool obstacleAhead(const IrReadings& ir, double threshold) const;
  bool obstacleBehind(const IrReadings& ir, double threshold) const;

 private:
  std::vector<IrSector> sector_of_;
  std::vector<double> bearing_of_;
};

struct ObstacleAvoidanceOptions {
  double trigger_threshold = 150.0;  // raw counts: an obstacle is "there" (≈ 3 cm white, 1.8 cm dark)
  double clear_threshold = 60.0;     // raw counts: the front sectors count as open space below this
  double front_half_width_rad = degToRad(60.0);  // sectors, see IrSectors
  double rear_half_width_rad = degToRad(45.0);
  double back_off_speed_m_per_s = 0.03;
  double back_off_s = 0.4;            // ≈ 1.2 cm, only when a front sector is active and the rear is clear
  double turn_speed_rad_per_s = 1.5;  // wheels at ±4 cm/s for the Khepera wheel base
  double max_turn_s = 3.0;            // gives up turning towards open space after this (≈ 260°)
  double extra_turn_min_s = 0.1;      // randomised extra turn once the front is clear
  double extra_turn_max_s = 0.5;

  // Throws InvalidArgument naming the first offending field.
  void validate() const;
};

// Reads an avoidance section (trigger_threshold, clear_threshold) over *options; refuses other keys.
void parseObstacleAvoidanceOptions(const YamlReader& r, ObstacleAvoidanceOptions* options);

// The predefined motor responses of the lookup table.
enum class AvoidanceResponse {
  kNone,       // nothing in front: no avoidance needed
  kTurnLeft,   // turn counter-clockwise, away from an obstacle on the right
  kTurnRight,  // turn clockwise, away from an obstacle on the left
  kTurnAway,   // obstacles on both sides (head-on, corner): away from the side with the higher summed
               //   readings; when the sums differ by less than 10 % the side is drawn at random
};

const char* toString(AvoidanceResponse response);

class ObstacleAvoidance {
 public:
  // Throws InvalidArgument when the options are invalid or `sensors` is empty.
  ObstacleAvoidance(const std::vector<IrSensorPlacement>& sensors, const ObstacleAvoidanceOptions& options,
                    std::uint64_t seed);

  // Whether moving with `command` would drive into a detected obstacle: v > 0 with a front sector
  // active, or v < 0 with the rear sector active. Turning in place never collides (round robot).
  // Throws InvalidArgument when the readings do not match the sensor count.
  bool wouldCollide(const IrReadings& ir, const VelocityCommand& command) const;
  // The lookup: the response for the current pattern of active sectors (kNone when no front sector
  // is active; side sensors alone do not trigger, they only choose the side).
  AvoidanceResponse lookup(const IrReadings& ir) const;

  // Starts an avoidance episode at time t_s (counted in episodes()); the side of the turn is fixed
  // for the whole episode (so the robot cannot oscillate in a corner).
  void begin(double t_s, const IrReadings& ir);
  // The command while an episode is active; zero, and active() false, once it has ended.
  VelocityCommand update(double t_s, const IrReadings& ir);
  // The subsumption layer: continues an active episode; otherwise starts one when `intended` would
  // collide; otherwise passes `intended` through unchanged.
  VelocityCommand subsume(double t_s, const IrReadings& ir, const VelocityCommand& intended);
  // Ends an active episode at once (e.g. when the behaviour is cancelled); the episode stays counted
  // and lastEpisodeDuration_s() is not updated.
  void abort();

  bool active() const { return phase_ != Phase::kIdle; }
  int episodes() const { return episodes_; }
  void resetEpisodes() { episodes_ = 0; }
  // Turn direction of the current (or last) episode: +1 counter-clockwise, −1 clockwise.
  int turnSign() const { return turn_sign_; }
  // Duration of the last finished episode.
  double lastEpisodeDuration_s() const { return last_duration_s_; }

  const ObstacleAvoidanceOptions& options() const { return options_; }
  const IrSectors& sectors() const { return sectors_; }

 private:
  enum class Phase { kIdle, kBackOff, kTurn, kExtraTurn };

  bool sectorActive(const IrReadings& ir, IrSector sector) const;
  void finish(double t_s);

  ObstacleAvoidanceOptions options_;
  IrSectors sectors_;
  Random rng_;
  Phase phase_ = Phase::kIdle;
  double episode_start_s_ = 0.0;
  double phase_start_s_ = 0.0;
  double extra_turn_s_ = 0.0;
  int turn_sign_ = 1;
  int episodes_ = 0;
  double last_duration_s_ = 0.0;
};

}  // namespace vgn
