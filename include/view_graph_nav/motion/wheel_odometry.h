// Wheel odometry: encoder tick increments → body increments → path integration (pose and covariance),
// plus the current velocity. The odometry node is a thin wrapper around this class.
#pragma once

#include <string>

#include <Eigen/Core>

#include "view_graph_nav/motion/diff_drive.h"
#include "view_graph_nav/motion/path_integrator.h"

namespace vgn {

class WheelOdometry {
 public:
  // max_plausible_wheel_speed_m_per_s: readings implying a faster wheel are refused as corrupt.
  WheelOdometry(const DiffDriveGeometry& geometry, const PathIntegratorOptions& integrator,
                double max_plausible_wheel_speed_m_per_s = 1.0);

  // Adds one encoder reading (increments since the previous one) covering dt_s seconds. Returns false,
  // with the reason in *why, when the reading is implausible; the state is then unchanged.
  bool addTicks(long left_ticks, long right_ticks, double dt_s, std::string* why);

  void reset();
  Pose2 pose() const { return integrator_.pose(); }
  Eigen::Matrix3d covariance() const { return integrator_.covariance(); }
  double linearVelocity_m_per_s() const { return v_; }
  double angularVelocity_rad_per_s() const { return omega_; }
  // Variances of (v, 0, omega) from the motion model applied to the last increment over its duration.
  Eigen::Matrix3d twistCovariance() const { return twist_covariance_; }
  const PathIntegrator& integrator() const { return integrator_; }

 private:
  DiffDriveGeometry geometry_;
  PathIntegrator integrator_;
  double max_wheel_speed_;
  double v_ = 0.0;
  double omega_ = 0.0;
  Eigen::Matrix3d twist_covariance_ = Eigen::Matrix3d::Zero();
};

}  // namespace vgn
