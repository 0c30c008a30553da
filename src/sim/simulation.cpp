#include "view_graph_nav/sim/simulation.h"

#include <cmath>

#include "view_graph_nav/core/errors.h"

namespace vgn {

void SimulationOptions::validate() const {
  if (!(step_s > 0.0) || !std::isfinite(step_s)) throw InvalidArgument("step_s: expected a positive number");
  if (!(encoder_rate_hz > 0.0) || encoder_rate_hz * step_s > 1.0 + 1e-9) {
    throw InvalidArgument("encoder_rate_hz: expected a positive rate of at most 1 / step_s");
  }
  if (!(ir_rate_hz > 0.0) || ir_rate_hz * step_s > 1.0 + 1e-9) {
    throw InvalidArgument("ir_rate_hz: expected a positive rate of at most 1 / step_s");
  }
}

long Simulation::stepsPer(double rate_hz, double step_s) {
  return std::max(1L, std::lround(1.0 / (rate_hz * step_s)));
}

Simulation::Simulation(const Arena& arena, const RobotDescription& robot, const SimulationOptions& options)
    : robot_(robot),
      options_((options.validate(), options)),
      rng_(options.seed),
      world_(arena, robot.drive, options.step_s),
      caster_(arena),
      encoders_(robot.encoders, rng_.childSeed()),
      ir_(caster_, robot.ir),
      ir_rng_(rng_.childSeed()),
      encoder_every_(stepsPer(options.encoder_rate_hz, options.step_s)),
      ir_every_(stepsPer(options.ir_rate_hz, options.step_s)) {}

void Simulation::step(SimulationStep* out) {
  world_.step();
  ++steps_;
  const WheelTravel travel = world_.lastWheelTravel();
  const EncoderTicks ticks = encoders_.measure(travel.left_m, travel.right_m);
  pending_ticks_.left += ticks.left;
  pending_ticks_.right += ticks.right;

  out->encoders_due = steps_ % encoder_every_ == 0;
  if (out->encoders_due) {
    out->ticks = pending_ticks_;
    pending_ticks_ = EncoderTicks{};
  }
  out->ir_due = steps_ % ir_every_ == 0;
  if (out->ir_due) out->ir = ir_.read(world_.pose(), ir_rng_);
}

}  // namespace vgn
