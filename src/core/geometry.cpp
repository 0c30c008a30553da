#include "view_graph_nav/core/geometry.h"

#include <cmath>

namespace vgn {

double wrapAngle(double angle_rad) {
  double a = std::fmod(angle_rad, kTwoPi);  // (-2π, 2π)
  if (a <= -kPi) a += kTwoPi;
  if (a > kPi) a -= kTwoPi;
  return a;
}

Eigen::Matrix2d rotation(double theta_rad) {
  const double c = std::cos(theta_rad);
  const double s = std::sin(theta_rad);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

Pose2 compose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.theta);
  const double s = std::sin(a.theta);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrapAngle(a.theta + b.theta)};
}

Pose2 inverse(const Pose2& a) {
  const double c = std::cos(a.theta);
  const double s = std::sin(a.theta);
  return {-c * a.x - s * a.y, s * a.x - c * a.y, wrapAngle(-a.theta)};
}

Pose2 between(const Pose2& a, const Pose2& b) { return compose(inverse(a), b); }

Eigen::Vector2d transformPoint(const Pose2& frame, const Eigen::Vector2d& point) {
  return rotation(frame.theta) * point + frame.position();
}

Pose2 applyMotion(const Pose2& pose, const PolarMotion& motion) {
  // Eq. 3, corrected: the heading is θ + turn (the printed third row adds φ_t twice).
  const double heading = pose.theta + motion.turn_rad;
  return {pose.x + motion.distance_m * std::cos(heading), pose.y + motion.distance_m * std::sin(heading),
          wrapAngle(heading)};
}

}  // namespace vgn
