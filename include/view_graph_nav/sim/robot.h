// The simulated robot's proprioceptive and proximity sensors: wheel encoders with systematic and
// random error, and 8 IR proximity sensors (Khepera layout, notes §7).
#pragma once

#include <cstdint>
#include <vector>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/robot/robot_description.h"
#include "view_graph_nav/sim/ray_caster.h"

namespace vgn {

struct EncoderTicks {
  std::int32_t left = 0;
  std::int32_t right = 0;
};

class WheelEncoders {
 public:
  WheelEncoders(const EncoderOptions& options, std::uint64_t seed);
  // Measures one step of true wheel travel (metres, signed) and returns the tick increments.
  EncoderTicks measure(double true_left_m, double true_right_m);
  const EncoderOptions& options() const { return options_; }

 private:
  EncoderOptions options_;
  Random rng_;
  double carry_left_ = 0.0;   // fractional ticks not yet reported
  double carry_right_ = 0.0;
};

// Response: value = max_value · reflectance_gain(r) · (1 - d / max_range)^exponent for d < max_range,
// 0 beyond; reflectance_gain(r) = min_gain + (1 - min_gain) · r, so dark surfaces answer later.
// Each sensor casts `rays` rays across its aperture and reports the strongest answer; then
// multiplicative noise (noise_fraction) and rounding to the 10-bit range.
class IrSensors {
 public:
  IrSensors(const RayCaster& caster, const IrOptions& options);
  // Readings at the robot pose `pose` (world frame), one per sensor in the order of options.sensors.
  std::vector<std::uint16_t> read(const Pose2& pose, Random& rng) const;
  // The noise-free response to a surface of reflectance `r` at distance `d`.
  static double response(double distance_m, double reflectance, const IrOptions& options);
  const IrOptions& options() const { return options_; }

 private:
  const RayCaster& caster_;
  IrOptions options_;
};

}  // namespace vgn
