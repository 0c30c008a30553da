// The simulated robot's proprioceptive and proximity sensors: wheel encoders with systematic and
// random error, and 8 IR proximity sensors (Khepera layout, notes §7).
#pragma once

#include <cstdint>
#include <vector>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/sim/ray_caster.h"

namespace vgn {

// Encoder error model. Systematic: each wheel's measured travel is scaled by (1 + scale_error)
// (unequal wheel diameters, Borenstein & Feng 1996). Random: each wheel's travel gets zero-mean
// Gaussian noise whose VARIANCE is random_variance_per_m · |travel| (a random walk in the travelled
// distance, so it does not depend on the encoder rate). Quantisation: whole ticks are reported and
// the fractional remainder is carried to the next reading (no distance is lost).
struct EncoderOptions {
  double ticks_per_m = 12000.0;
  double left_scale_error = 0.0;
  double right_scale_error = 0.0;
  double random_variance_per_m = 1e-5;  // [m²/m] per wheel

  void validate() const;  // throws InvalidArgument naming the field
};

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

struct IrSensorPlacement {
  double x_m = 0.0;
  double y_m = 0.0;
  double bearing_rad = 0.0;
};

// Response: value = max_value · reflectance_gain(r) · (1 - d / max_range)^exponent for d < max_range,
// 0 beyond; reflectance_gain(r) = min_gain + (1 - min_gain) · r, so dark surfaces answer later.
// Each sensor casts `rays` rays across its aperture and reports the strongest answer; then
// multiplicative noise (noise_fraction) and rounding to the 10-bit range.
struct IrOptions {
  std::vector<IrSensorPlacement> sensors = defaultKheperaLayout();
  double max_range_m = 0.05;
  double aperture_rad = degToRad(30.0);
  int rays = 3;
  double exponent = 2.0;
  double min_gain = 0.3;
  double noise_fraction = 0.01;
  int max_value = 1023;

  static std::vector<IrSensorPlacement> defaultKheperaLayout();
  void validate() const;  // throws InvalidArgument naming the field
};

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
