#include "view_graph_nav/robot/robot_description.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/validation.h"
#include "view_graph_nav/core/yaml_params.h"

namespace vgn {

namespace {

// Guard against int overflow of pixels × azimuth_subrays and absurd allocations.
constexpr long long kMaxSubrays = 10'000'000;

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

void requirePositiveFinite(double x, const char* where) {
  if (!(x > 0.0) || !std::isfinite(x)) {
    throw InvalidArgument(std::string(where) + ": expected a positive finite number, got " + num(x));
  }
}

[[noreturn]] void refuse(const std::string& field, const std::string& expected, const std::string& got) {
  throw InvalidArgument("CameraOptions: " + field + ": expected " + expected + ", got " + got);
}

// Runs an options struct's own validate(); its InvalidArgument becomes a ConfigError that names the
// file and the section.
template <typename Options>
void validateSection(const Options& options, const std::string& source, const std::string& section) {
  rethrowAsConfigError(source + ": " + section, [&] { options.validate(); });
}

}  // namespace

void DiffDriveGeometry::validate() const {
  const char* where = "DiffDriveGeometry";
  requirePositive(where, "body_radius_m", body_radius_m);
  requirePositive(where, "wheel_base_m", wheel_base_m);
  requirePositive(where, "wheel_radius_m", wheel_radius_m);
  requirePositive(where, "ticks_per_m", ticks_per_m);
  requirePositive(where, "max_wheel_speed_m_per_s", max_wheel_speed_m_per_s);
  requirePositive(where, "max_wheel_accel_m_per_s2", max_wheel_accel_m_per_s2);
}

void EncoderOptions::validate() const {
  requirePositiveFinite(ticks_per_m, "EncoderOptions.ticks_per_m");
  if (!std::isfinite(left_scale_error) || !(std::abs(left_scale_error) < 1.0)) {
    throw InvalidArgument("EncoderOptions.left_scale_error: expected a finite number in (-1, 1), got " +
                          num(left_scale_error));
  }
  if (!std::isfinite(right_scale_error) || !(std::abs(right_scale_error) < 1.0)) {
    throw InvalidArgument("EncoderOptions.right_scale_error: expected a finite number in (-1, 1), got " +
                          num(right_scale_error));
  }
  if (!std::isfinite(random_variance_per_m) || !(random_variance_per_m >= 0.0)) {
    throw InvalidArgument("EncoderOptions.random_variance_per_m: expected a finite number >= 0, got " +
                          num(random_variance_per_m));
  }
}

std::vector<double> irBearings(const IrOptions& ir) {
  std::vector<double> out;
  out.reserve(ir.sensors.size());
  for (const IrSensorPlacement& s : ir.sensors) out.push_back(s.bearing_rad);
  return out;
}

std::vector<IrSensorPlacement> IrOptions::defaultKheperaLayout() {
  // Notes §7: (x mm, y mm, bearing deg), counter-clockwise from the left side to the rear.
  const double table[8][3] = {{10, 24, 90},   {19, 17, 45},   {25, 6, 0},      {25, -6, 0},
                              {19, -17, -45}, {10, -24, -90}, {-24, -10, 180}, {-24, 10, 180}};
  std::vector<IrSensorPlacement> layout;
  for (const auto& row : table) {
    layout.push_back(IrSensorPlacement{row[0] * 1e-3, row[1] * 1e-3, degToRad(row[2])});
  }
  return layout;
}

void IrOptions::validate() const {
  if (sensors.empty()) throw InvalidArgument("IrOptions.sensors: expected at least one sensor");
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const IrSensorPlacement& s = sensors[i];
    if (!std::isfinite(s.x_m) || !std::isfinite(s.y_m) || !std::isfinite(s.bearing_rad)) {
      throw InvalidArgument("IrOptions.sensors[" + std::to_string(i) + "]: expected a finite placement");
    }
  }
  requirePositiveFinite(max_range_m, "IrOptions.max_range_m");
  if (!std::isfinite(aperture_rad) || !(aperture_rad >= 0.0) || !(aperture_rad < kPi)) {
    throw InvalidArgument("IrOptions.aperture_rad: expected a number in [0, pi), got " + num(aperture_rad));
  }
  if (rays < 1) throw InvalidArgument("IrOptions.rays: expected at least 1, got " + std::to_string(rays));
  requirePositiveFinite(exponent, "IrOptions.exponent");
  if (!(min_gain >= 0.0) || !(min_gain <= 1.0)) {
    throw InvalidArgument("IrOptions.min_gain: expected a number in [0, 1], got " + num(min_gain));
  }
  if (!std::isfinite(noise_fraction) || !(noise_fraction >= 0.0)) {
    throw InvalidArgument("IrOptions.noise_fraction: expected a finite number >= 0, got " +
                          num(noise_fraction));
  }
  if (max_value < 1 || max_value > std::numeric_limits<std::uint16_t>::max()) {
    throw InvalidArgument("IrOptions.max_value: expected an integer in [1, 65535], got " +
                          std::to_string(max_value));
  }
}

void CameraOptions::validate() const {
  if (pixels <= 0) refuse("pixels", "a positive integer", std::to_string(pixels));
  if (azimuth_subrays <= 0) refuse("azimuth_subrays", "a positive integer", std::to_string(azimuth_subrays));
  if (elevation_samples <= 0) {
    refuse("elevation_samples", "a positive integer", std::to_string(elevation_samples));
  }
  if (static_cast<long long>(pixels) * azimuth_subrays > kMaxSubrays) {
    refuse("pixels", "pixels × azimuth_subrays <= " + std::to_string(kMaxSubrays),
           std::to_string(pixels) + " × " + std::to_string(azimuth_subrays));
  }
  if (!std::isfinite(height_m) || height_m <= 0.0) refuse("height_m", "a positive number", num(height_m));
  const double half_pi = 0.5 * kPi;
  if (!std::isfinite(elevation_min_rad) || elevation_min_rad <= -half_pi || elevation_min_rad >= half_pi) {
    refuse("elevation_min_rad", "a number in (-pi/2, pi/2)", num(elevation_min_rad));
  }
  if (!std::isfinite(elevation_max_rad) || elevation_max_rad <= -half_pi || elevation_max_rad >= half_pi) {
    refuse("elevation_max_rad", "a number in (-pi/2, pi/2)", num(elevation_max_rad));
  }
  if (!(elevation_min_rad < elevation_max_rad)) {
    refuse("elevation_min_rad", "less than elevation_max_rad (" + num(elevation_max_rad) + ")",
           num(elevation_min_rad));
  }
  if (!std::isfinite(blind_spot_width_rad) || blind_spot_width_rad < 0.0 || blind_spot_width_rad >= kTwoPi) {
    refuse("blind_spot_width_rad", "a number in [0, 2pi)", num(blind_spot_width_rad));
  }
  if (!std::isfinite(blind_spot_center_rad)) {
    refuse("blind_spot_center_rad", "a finite number", num(blind_spot_center_rad));
  }
  if (!std::isfinite(noise_stddev) || noise_stddev < 0.0) {
    refuse("noise_stddev", "a non-negative number", num(noise_stddev));
  }
  // The spot must leave at least one pixel to interpolate from.
  int blind = 0;
  for (int n = 0; n < pixels; ++n) {
    const double d = wrapAngle(n * (kTwoPi / pixels) - blind_spot_center_rad);
    if (std::abs(d) < 0.5 * blind_spot_width_rad - 1e-9) ++blind;
  }
  if (blind == pixels) {
    refuse("blind_spot_width_rad", "a spot leaving at least one of the " + std::to_string(pixels) +
           " pixels outside it", num(blind_spot_width_rad));
  }
}

RobotDescription parseRobotDescription(const YAML::Node& node, const std::string& source) {
  const YamlReader top(node, source);
  if (top.requiredString("format") != "view_graph_nav/robot") {
    top.fail("format", "'view_graph_nav/robot'", "'" + top.requiredString("format") + "'");
  }
  if (top.optionalInt("version", 0) != 1) top.fail("version", "1", std::to_string(top.optionalInt("version", 0)));

  RobotDescription robot;
  if (top.has("drive")) {
    const YamlReader r = top.child("drive");
    DiffDriveGeometry& d = robot.drive;
    d.body_radius_m = r.positiveDouble("body_radius_m", d.body_radius_m);
    d.wheel_base_m = r.positiveDouble("wheel_base_m", d.wheel_base_m);
    d.wheel_radius_m = r.positiveDouble("wheel_radius_m", d.wheel_radius_m);
    d.ticks_per_m = r.positiveDouble("ticks_per_m", d.ticks_per_m);
    d.max_wheel_speed_m_per_s = r.positiveDouble("max_wheel_speed_m_per_s", d.max_wheel_speed_m_per_s);
    d.max_wheel_accel_m_per_s2 = r.positiveDouble("max_wheel_accel_m_per_s2", d.max_wheel_accel_m_per_s2);
    r.finish();
  }
  validateSection(robot.drive, source, "drive");

  robot.encoders.ticks_per_m = robot.drive.ticks_per_m;
  if (top.has("encoders")) {
    const YamlReader r = top.child("encoders");
    EncoderOptions& e = robot.encoders;
    e.left_scale_error = r.optionalDouble("left_scale_error", e.left_scale_error);
    e.right_scale_error = r.optionalDouble("right_scale_error", e.right_scale_error);
    e.random_variance_per_m = r.nonNegativeDouble("random_variance_per_m", e.random_variance_per_m);
    r.finish();
  }
  validateSection(robot.encoders, source, "encoders");

  if (top.has("ir")) {
    const YamlReader r = top.child("ir");
    IrOptions& ir = robot.ir;
    ir.max_range_m = r.positiveDouble("max_range_m", ir.max_range_m);
    ir.aperture_rad = degToRad(r.nonNegativeDouble("aperture_deg", radToDeg(ir.aperture_rad)));
    ir.rays = r.positiveInt("rays", ir.rays);
    ir.exponent = r.positiveDouble("exponent", ir.exponent);
    ir.min_gain = r.unitDouble("min_gain", ir.min_gain);
    ir.noise_fraction = r.nonNegativeDouble("noise_fraction", ir.noise_fraction);
    ir.max_value = r.positiveInt("max_value", ir.max_value);
    if (r.has("sensors")) {
      const YamlList list = r.list("sensors", "a non-empty list of [x_m, y_m, bearing_deg]", 1);
      ir.sensors.clear();
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::vector<double> v = list.list(i, "a list of 3 numbers [x_m, y_m, bearing_deg]", 3, 3)
                                          .numbers(YamlRange::kFinite);
        ir.sensors.push_back({v[0], v[1], degToRad(v[2])});
      }
    }
    r.finish();
  }
  validateSection(robot.ir, source, "ir");

  if (top.has("camera")) {
    const YamlReader r = top.child("camera");
    CameraOptions& c = robot.camera;
    c.pixels = r.positiveInt("pixels", c.pixels);
    c.azimuth_subrays = r.positiveInt("azimuth_subrays", c.azimuth_subrays);
    c.elevation_samples = r.positiveInt("elevation_samples", c.elevation_samples);
    c.height_m = r.positiveDouble("height_m", c.height_m);
    c.elevation_min_rad = degToRad(r.optionalDouble("elevation_min_deg", radToDeg(c.elevation_min_rad)));
    c.elevation_max_rad = degToRad(r.optionalDouble("elevation_max_deg", radToDeg(c.elevation_max_rad)));
    c.blind_spot_width_rad = degToRad(r.nonNegativeDouble("blind_spot_width_deg", radToDeg(c.blind_spot_width_rad)));
    c.blind_spot_center_rad = degToRad(r.optionalDouble("blind_spot_center_deg", radToDeg(c.blind_spot_center_rad)));
    c.noise_stddev = r.nonNegativeDouble("noise_stddev", c.noise_stddev);
    r.finish();
  }
  validateSection(robot.camera, source, "camera");
  top.finish();
  return robot;
}

RobotDescription loadRobotDescription(const std::string& path) {
  return parseRobotDescription(loadYamlFile(path), path);
}

}  // namespace vgn
