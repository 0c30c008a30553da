#include "view_graph_nav/motion/wheel_odometry.h"

#include <cmath>
#include <cstdio>

#include "view_graph_nav/core/errors.h"

namespace vgn {

WheelOdometry::WheelOdometry(const DiffDriveGeometry& geometry, const PathIntegratorOptions& integrator,
                             double max_plausible_wheel_speed_m_per_s)
    : geometry_(geometry), integrator_(integrator), max_wheel_speed_(max_plausible_wheel_speed_m_per_s) {
  geometry_.validate();
  if (!(max_wheel_speed_ > 0.0)) throw InvalidArgument("max_plausible_wheel_speed_m_per_s: expected > 0");
}

bool WheelOdometry::addTicks(long left_ticks, long right_ticks, double dt_s, std::string* why) {
  const double left_m = static_cast<double>(left_ticks) / geometry_.ticks_per_m;
  const double right_m = static_cast<double>(right_ticks) / geometry_.ticks_per_m;
  if (!std::isfinite(dt_s) || dt_s <= 0.0) {
    if (why) *why = "the reading's time step is not positive (stamps out of order?)";
    return false;
  }
  // One tick of slack for quantisation.
  const double limit_m = max_wheel_speed_ * dt_s + 1.0 / geometry_.ticks_per_m;
  if (std::abs(left_m) > limit_m || std::abs(right_m) > limit_m) {
    if (why) {
      char buffer[200];
      std::snprintf(buffer, sizeof(buffer),
                    "implausible encoder increment (left %ld, right %ld ticks in %.3f s: faster than %.2f m/s)",
                    left_ticks, right_ticks, dt_s, max_wheel_speed_);
      *why = buffer;
    }
    return false;
  }
  const BodyIncrement inc = bodyIncrementFromWheels(left_m, right_m, geometry_.wheel_base_m);
  integrator_.addIncrement(inc);
  v_ = inc.ds_m / dt_s;
  omega_ = inc.dtheta_rad / dt_s;
  // Velocity variances: the motion model's variances of this increment, scaled to rates.
  OdometryIncrement as_motion;
  as_motion.rot1_rad = 0.0;
  as_motion.trans_m = std::abs(inc.ds_m);
  as_motion.rot2_rad = inc.dtheta_rad;
  const Eigen::Vector3d var = incrementVariances(as_motion, integrator_.options().model);
  twist_covariance_.setZero();
  twist_covariance_(0, 0) = var(1) / (dt_s * dt_s);
  twist_covariance_(2, 2) = (var(0) + var(2)) / (dt_s * dt_s);
  return true;
}

void WheelOdometry::reset() {
  integrator_.reset();
  v_ = omega_ = 0.0;
  twist_covariance_.setZero();
}

}  // namespace vgn
