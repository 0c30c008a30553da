#include "view_graph_nav/motion/diff_drive.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/validation.h"

namespace vgn {

namespace {

// sin(x) / x, smooth through x = 0: below |x| = 1e-3 the Taylor series 1 - x²/6 + x⁴/120 is exact to
// ~x⁶/5040 ≈ 2e-22, far below double precision, and avoids the 0/0 of the closed form.
double sinc(double x) {
  if (std::abs(x) < 1e-3) {
    const double x2 = x * x;
    return 1.0 - x2 / 6.0 + x2 * x2 / 120.0;
  }
  return std::sin(x) / x;
}

}  // namespace

WheelSpeeds wheelSpeedsFromTwist(double v_m_per_s, double omega_rad_per_s,
                                 const DiffDriveGeometry& geometry) {
  geometry.validate();
  requireFinite("wheelSpeedsFromTwist", "v_m_per_s", v_m_per_s);
  requireFinite("wheelSpeedsFromTwist", "omega_rad_per_s", omega_rad_per_s);
  // Notes §7: v = (l + r) / 2, ω = (r − l) / b.
  const double half_base = 0.5 * geometry.wheel_base_m;
  WheelSpeeds speeds;
  speeds.left_m_per_s = v_m_per_s - omega_rad_per_s * half_base;
  speeds.right_m_per_s = v_m_per_s + omega_rad_per_s * half_base;
  // Scaling both wheels by the same factor scales v and ω together, so the curvature ω / v is kept.
  const double fastest = std::max(std::abs(speeds.left_m_per_s), std::abs(speeds.right_m_per_s));
  if (fastest > geometry.max_wheel_speed_m_per_s) {
    const double scale = geometry.max_wheel_speed_m_per_s / fastest;
    speeds.left_m_per_s *= scale;
    speeds.right_m_per_s *= scale;
  }
  return speeds;
}

BodyIncrement bodyIncrementFromWheels(double left_m, double right_m, double wheel_base_m) {
  requirePositive("bodyIncrementFromWheels", "wheel_base_m", wheel_base_m);
  requireFinite("bodyIncrementFromWheels", "left_m", left_m);
  requireFinite("bodyIncrementFromWheels", "right_m", right_m);
  return {0.5 * (left_m + right_m), (right_m - left_m) / wheel_base_m};
}

void wheelsFromBodyIncrement(const BodyIncrement& increment, double wheel_base_m, double* left_m,
                             double* right_m) {
  requirePositive("wheelsFromBodyIncrement", "wheel_base_m", wheel_base_m);
  requireFinite("wheelsFromBodyIncrement", "increment.ds_m", increment.ds_m);
  requireFinite("wheelsFromBodyIncrement", "increment.dtheta_rad", increment.dtheta_rad);
  if (left_m == nullptr || right_m == nullptr) {
    throw InvalidArgument("wheelsFromBodyIncrement: left_m and right_m must not be null");
  }
  const double half_turn = 0.5 * increment.dtheta_rad * wheel_base_m;
  *left_m = increment.ds_m - half_turn;
  *right_m = increment.ds_m + half_turn;
}

Pose2 integrateArc(const Pose2& pose, const BodyIncrement& increment) {
  requireFinite("integrateArc", "pose.x", pose.x);
  requireFinite("integrateArc", "pose.y", pose.y);
  requireFinite("integrateArc", "pose.theta", pose.theta);
  requireFinite("integrateArc", "increment.ds_m", increment.ds_m);
  requireFinite("integrateArc", "increment.dtheta_rad", increment.dtheta_rad);
  // An arc of length ds turning by dθ has the chord 2·(ds/dθ)·sin(dθ/2) = ds·sinc(dθ/2), pointing along
  // the mean heading θ + dθ/2; sinc keeps it smooth down to the straight line at dθ = 0.
  const double half = 0.5 * increment.dtheta_rad;
  const double chord = increment.ds_m * sinc(half);
  const double heading = pose.theta + half;
  return {pose.x + chord * std::cos(heading), pose.y + chord * std::sin(heading),
          wrapAngle(pose.theta + increment.dtheta_rad)};
}

}  // namespace vgn
