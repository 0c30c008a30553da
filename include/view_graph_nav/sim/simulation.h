// One simulated robot in an arena: the Box2D world, the wheel encoders and the IR sensors, stepped at
// a fixed rate, with sensor readings due at their own rates. The arena_sim node and the in-process
// tools and benchmarks share this class; the same seed gives the same run.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "view_graph_nav/core/random.h"
#include "view_graph_nav/sim/arena.h"
#include "view_graph_nav/sim/ray_caster.h"
#include "view_graph_nav/sim/robot.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/sim/world.h"

namespace vgn {

struct SimulationOptions {
  double step_s = 0.01;
  double encoder_rate_hz = 50.0;
  double ir_rate_hz = 20.0;
  std::uint64_t seed = 1;

  void validate() const;  // throws InvalidArgument naming the field
};

struct SimulationStep {
  bool encoders_due = false;
  EncoderTicks ticks;               // increments since the previous encoder reading
  bool ir_due = false;
  std::vector<std::uint16_t> ir;    // filled when ir_due
};

class Simulation {
 public:
  Simulation(const Arena& arena, const RobotDescription& robot, const SimulationOptions& options);

  // Throws InvalidArgument on a non-finite command (the previous command stays).
  void setCommand(double v_m_per_s, double omega_rad_per_s) { world_.setCommand(v_m_per_s, omega_rad_per_s); }
  void step(SimulationStep* out);

  Pose2 pose() const { return world_.pose(); }
  double time_s() const { return world_.time_s(); }
  long steps() const { return steps_; }
  bool setPose(const Pose2& pose, std::string* why) { return world_.setPose(pose, why); }

  const ArenaWorld& world() const { return world_; }
  const RayCaster& rayCaster() const { return caster_; }
  const RobotDescription& robot() const { return robot_; }
  const SimulationOptions& options() const { return options_; }

 private:
  static long stepsPer(double rate_hz, double step_s);

  RobotDescription robot_;
  SimulationOptions options_;
  Random rng_;
  ArenaWorld world_;
  RayCaster caster_;
  WheelEncoders encoders_;
  IrSensors ir_;
  Random ir_rng_;
  long steps_ = 0;
  long encoder_every_;
  long ir_every_;
  EncoderTicks pending_ticks_;
};

}  // namespace vgn
