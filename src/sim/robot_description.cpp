#include "view_graph_nav/sim/robot_description.h"

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/yaml_params.h"

namespace vgn {

namespace {

// Runs an options struct's own validate() and turns its InvalidArgument into a ConfigError that names
// the file and the section.
template <typename Options>
void validateSection(const Options& options, const std::string& source, const std::string& section) {
  try {
    options.validate();
  } catch (const InvalidArgument& e) {
    throw ConfigError(source + ": " + section + ": " + e.what());
  }
}

}  // namespace

RobotDescription parseRobotDescription(const YAML::Node& node, const std::string& source) {
  const YamlReader top(node, source);
  top.rejectUnknownKeys({"format", "version", "drive", "encoders", "ir", "camera"});
  if (top.requiredString("format") != "view_graph_nav/robot") {
    top.fail("format", "'view_graph_nav/robot'", "'" + top.requiredString("format") + "'");
  }
  if (top.optionalInt("version", 0) != 1) top.fail("version", "1", std::to_string(top.optionalInt("version", 0)));

  RobotDescription robot;
  if (top.has("drive")) {
    const YamlReader r = top.child("drive");
    r.rejectUnknownKeys({"body_radius_m", "wheel_base_m", "wheel_radius_m", "ticks_per_m",
                         "max_wheel_speed_m_per_s", "max_wheel_accel_m_per_s2"});
    DiffDriveGeometry& d = robot.drive;
    d.body_radius_m = r.positiveDouble("body_radius_m", d.body_radius_m);
    d.wheel_base_m = r.positiveDouble("wheel_base_m", d.wheel_base_m);
    d.wheel_radius_m = r.positiveDouble("wheel_radius_m", d.wheel_radius_m);
    d.ticks_per_m = r.positiveDouble("ticks_per_m", d.ticks_per_m);
    d.max_wheel_speed_m_per_s = r.positiveDouble("max_wheel_speed_m_per_s", d.max_wheel_speed_m_per_s);
    d.max_wheel_accel_m_per_s2 = r.positiveDouble("max_wheel_accel_m_per_s2", d.max_wheel_accel_m_per_s2);
  }
  validateSection(robot.drive, source, "drive");

  robot.encoders.ticks_per_m = robot.drive.ticks_per_m;
  if (top.has("encoders")) {
    const YamlReader r = top.child("encoders");
    r.rejectUnknownKeys({"left_scale_error", "right_scale_error", "random_variance_per_m"});
    EncoderOptions& e = robot.encoders;
    e.left_scale_error = r.optionalDouble("left_scale_error", e.left_scale_error);
    e.right_scale_error = r.optionalDouble("right_scale_error", e.right_scale_error);
    e.random_variance_per_m = r.nonNegativeDouble("random_variance_per_m", e.random_variance_per_m);
  }
  validateSection(robot.encoders, source, "encoders");

  if (top.has("ir")) {
    const YamlReader r = top.child("ir");
    r.rejectUnknownKeys({"max_range_m", "aperture_deg", "rays", "exponent", "min_gain", "noise_fraction",
                         "max_value", "sensors"});
    IrOptions& ir = robot.ir;
    ir.max_range_m = r.positiveDouble("max_range_m", ir.max_range_m);
    ir.aperture_rad = degToRad(r.nonNegativeDouble("aperture_deg", radToDeg(ir.aperture_rad)));
    ir.rays = r.positiveInt("rays", ir.rays);
    ir.exponent = r.positiveDouble("exponent", ir.exponent);
    ir.min_gain = r.unitDouble("min_gain", ir.min_gain);
    ir.noise_fraction = r.nonNegativeDouble("noise_fraction", ir.noise_fraction);
    ir.max_value = r.positiveInt("max_value", ir.max_value);
    if (r.has("sensors")) {
      const YAML::Node list = r.node()["sensors"];
      if (!list.IsSequence() || list.size() == 0) r.fail("sensors", "a non-empty list of [x_m, y_m, bearing_deg]");
      ir.sensors.clear();
      for (std::size_t i = 0; i < list.size(); ++i) {
        YAML::Node wrapper;
        wrapper["v"] = list[i];
        const YamlReader item(wrapper, source, r.keyName("sensors[" + std::to_string(i) + "]"));
        const std::vector<double> v = item.doubleList("v", 3);
        ir.sensors.push_back({v[0], v[1], degToRad(v[2])});
      }
    }
  }
  validateSection(robot.ir, source, "ir");

  if (top.has("camera")) {
    const YamlReader r = top.child("camera");
    r.rejectUnknownKeys({"pixels", "azimuth_subrays", "elevation_samples", "height_m", "elevation_min_deg",
                         "elevation_max_deg", "blind_spot_width_deg", "blind_spot_center_deg", "noise_stddev"});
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
  }
  validateSection(robot.camera, source, "camera");
  return robot;
}

RobotDescription loadRobotDescription(const std::string& path) {
  return parseRobotDescription(loadYamlFile(path), path);
}

}  // namespace vgn
