// The robot description file (config/robot.yaml): body and wheel geometry, encoder error model, IR
// sensor layout and response, panoramic camera. Shared by the simulator (which needs the truth), the
// renderer (the camera) and the odometry node (wheel base and ticks per metre).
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

#include <yaml-cpp/yaml.h>

#include "view_graph_nav/motion/diff_drive.h"
#include "view_graph_nav/sim/robot.h"
#include "view_graph_nav/vision/panorama_renderer.h"

namespace vgn {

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
