// Differential-drive kinematics of a Khepera-like robot (notes §7).
#pragma once

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/robot/robot_description.h"

namespace vgn {

struct WheelSpeeds {
  double left_m_per_s = 0.0;
  double right_m_per_s = 0.0;
};

// Wheel speeds for a body twist (v forward, omega counter-clockwise); when a wheel would exceed the
// speed limit both are scaled down together, so the curvature of the commanded path is kept.
WheelSpeeds wheelSpeedsFromTwist(double v_m_per_s, double omega_rad_per_s, const DiffDriveGeometry& geometry);

// Body motion from wheel travel: ds = (l + r) / 2, dtheta = (r - l) / wheel_base.
struct BodyIncrement {
  double ds_m = 0.0;
  double dtheta_rad = 0.0;
};
BodyIncrement bodyIncrementFromWheels(double left_m, double right_m, double wheel_base_m);
// Inverse of bodyIncrementFromWheels.
void wheelsFromBodyIncrement(const BodyIncrement& increment, double wheel_base_m, double* left_m, double* right_m);

// Exact integration of a body increment along a circular arc (a straight line when dtheta = 0).
Pose2 integrateArc(const Pose2& pose, const BodyIncrement& increment);

}  // namespace vgn
