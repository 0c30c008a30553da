// The robot description file (config/robot.yaml): body and wheel geometry, encoder error model, IR
// sensor layout and response, panoramic camera. Plain data types and their checks, shared by the
// simulator (which needs the truth), the renderer (the camera), the controllers (IR placement) and the
// odometry node (wheel base and ticks per metre); this layer includes only core/.
//
//   format: view_graph_nav/robot
//   version: 1
//   drive: {body_radius_m, wheel_base_m, wheel_radius_m, ticks_per_m, max_wheel_speed_m_per_s,
//           max_wheel_accel_m_per_s2}
//   encoders: {left_scale_error, right_scale_error, random_variance_per_m}
//   ir: {max_range_m, aperture_deg, rays, exponent, min_gain, noise_fraction, max_value,
//        sensors: [[x_m, y_m, bearing_deg], ...]}
//   camera: {pixels, azimuth_subrays, elevation_samples, height_m, elevation_min_deg, elevation_max_deg,
//            blind_spot_width_deg, blind_spot_center_deg, noise_stddev}
// Every section and key is optional (defaults are the Khepera values of the notes §7); unknown keys
// are refused.
#pragma once

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "view_graph_nav/core/geometry.h"

namespace vgn {

// Differential-drive geometry of a Khepera-like robot (notes §7).
struct DiffDriveGeometry {
  double body_radius_m = 0.0275;           // Ø 55 mm
  double wheel_base_m = 0.053;             // distance between the wheel contact points
  double wheel_radius_m = 0.008;
  double ticks_per_m = 12000.0;            // ≈ 12 encoder pulses per mm of wheel travel
  double max_wheel_speed_m_per_s = 0.15;   // cruising speed is ≈ 0.04 m/s
  double max_wheel_accel_m_per_s2 = 1.0;

  // Throws InvalidArgument naming the first field that is not a positive finite number.
  void validate() const;
};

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

// One IR proximity sensor in base_link.
struct IrSensorPlacement {
  double x_m = 0.0;
  double y_m = 0.0;
  double bearing_rad = 0.0;
};

// IR sensor layout and response; the response model itself is IrSensors::response (sim/robot.h).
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

// Panoramic horizon camera (the renderer is sim/panorama_renderer.h).
struct CameraOptions {
  int pixels = 72;
  int azimuth_subrays = 4;
  int elevation_samples = 3;
  double height_m = 0.09;
  double elevation_min_rad = degToRad(-10.0);
  double elevation_max_rad = degToRad(20.0);
  // Optional blind spot (the Khepera's cable, 15°), centred on blind_spot_center_rad in the robot
  // frame; its pixels are filled by linear interpolation between the nearest pixels outside it.
  // A pixel is blind when its centre lies strictly inside the spot (a centre on the border, to
  // 1e-9 rad, is not).
  double blind_spot_width_rad = 0.0;
  double blind_spot_center_rad = kPi;
  double noise_stddev = 2.0;  // grey levels, applied when render() is given a Random

  // Throws InvalidArgument naming the offending field.
  void validate() const;
};

// The sensors' bearings in the robot frame, in the order of their readings.
std::vector<double> irBearings(const IrOptions& ir);

struct RobotDescription {
  DiffDriveGeometry drive;
  EncoderOptions encoders;
  IrOptions ir;
  CameraOptions camera;
};

// Throws ConfigError "SOURCE: KEY: expected …".
RobotDescription parseRobotDescription(const YAML::Node& node, const std::string& source);
RobotDescription loadRobotDescription(const std::string& path);

}  // namespace vgn
