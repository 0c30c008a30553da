// Wheel encoders and IR proximity sensors of the simulated Khepera-like robot (notes §7).
#include "view_graph_nav/sim/robot.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// Reports the whole ticks of `travel_m` plus the carried fraction; the rest stays in *carry.
std::int32_t quantise(double travel_m, double ticks_per_m, double* carry, const char* wheel) {
  const double exact = travel_m * ticks_per_m + *carry;
  const double whole = std::round(exact);
  if (!(std::abs(whole) < static_cast<double>(std::numeric_limits<std::int32_t>::max()))) {
    throw InvalidArgument(std::string("WheelEncoders::measure: ") + wheel + " travel " + num(travel_m) +
                          " m overflows the 32-bit tick count");
  }
  *carry = exact - whole;  // in [-0.5, 0.5]: the cumulative count is the rounded cumulative travel
  return static_cast<std::int32_t>(whole);
}

}  // namespace

WheelEncoders::WheelEncoders(const EncoderOptions& options, std::uint64_t seed)
    : options_(options), rng_(seed) {
  options_.validate();
}

EncoderTicks WheelEncoders::measure(double true_left_m, double true_right_m) {
  if (!std::isfinite(true_left_m) || !std::isfinite(true_right_m)) {
    throw InvalidArgument("WheelEncoders::measure: expected finite wheel travel, got left=" +
                          num(true_left_m) + " right=" + num(true_right_m));
  }
  // Systematic error (scale) and a random walk in travelled distance: variance ∝ |travel|, so the
  // accumulated error does not depend on how often the encoders are read.
  const double left = true_left_m * (1.0 + options_.left_scale_error) +
                      rng_.gaussian(std::sqrt(options_.random_variance_per_m * std::abs(true_left_m)));
  const double right = true_right_m * (1.0 + options_.right_scale_error) +
                       rng_.gaussian(std::sqrt(options_.random_variance_per_m * std::abs(true_right_m)));
  EncoderTicks ticks;
  ticks.left = quantise(left, options_.ticks_per_m, &carry_left_, "left");
  ticks.right = quantise(right, options_.ticks_per_m, &carry_right_, "right");
  return ticks;
}

IrSensors::IrSensors(const RayCaster& caster, const IrOptions& options) : caster_(caster), options_(options) {
  options_.validate();
}

double IrSensors::response(double distance_m, double reflectance, const IrOptions& options) {
  if (std::isnan(distance_m) || !std::isfinite(reflectance)) {
    throw InvalidArgument("IrSensors::response: expected a distance and a finite reflectance, got d=" +
                          num(distance_m) + " r=" + num(reflectance));
  }
  const double d = std::max(0.0, distance_m);
  if (d >= options.max_range_m) return 0.0;
  const double r = std::clamp(reflectance, 0.0, 1.0);
  const double gain = options.min_gain + (1.0 - options.min_gain) * r;
  return options.max_value * gain * std::pow(1.0 - d / options.max_range_m, options.exponent);
}

std::vector<std::uint16_t> IrSensors::read(const Pose2& pose, Random& rng) const {
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta)) {
    throw InvalidArgument("IrSensors::read: expected a finite pose");
  }
  std::vector<std::uint16_t> values;
  values.reserve(options_.sensors.size());
  for (const IrSensorPlacement& s : options_.sensors) {
    const Eigen::Vector2d origin = transformPoint(pose, Eigen::Vector2d(s.x_m, s.y_m));
    double best = 0.0;
    for (int k = 0; k < options_.rays; ++k) {
      // Rays spread evenly over the aperture, edges included; one ray looks along the bearing.
      const double fraction = options_.rays == 1 ? 0.5 : static_cast<double>(k) / (options_.rays - 1);
      const double offset = options_.aperture_rad * (fraction - 0.5);
      RayHit hit;
      if (caster_.castFirst(origin, pose.theta + s.bearing_rad + offset, options_.max_range_m, &hit)) {
        best = std::max(best, response(hit.distance_m, hit.reflectance, options_));
      }
    }
    // One draw per sensor whatever the scene, so the random stream does not depend on it.
    const double noisy = best * (1.0 + rng.gaussian(options_.noise_fraction));
    const double clamped = std::clamp(std::round(noisy), 0.0, static_cast<double>(options_.max_value));
    values.push_back(static_cast<std::uint16_t>(clamped));
  }
  return values;
}

}  // namespace vgn
