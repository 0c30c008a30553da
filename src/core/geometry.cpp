#include "view_graph_nav/core/geometry.h"

#include <algorithm>
#include <cmath>

#include "view_graph_nav/core/errors.h"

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

double discUnionArea_m2(const std::vector<Eigen::Vector2d>& centres, double radius_m, double cell_m) {
  if (!(cell_m > 0.0) || !(radius_m > 0.0) || !std::isfinite(cell_m) || !std::isfinite(radius_m)) {
    throw InvalidArgument("discUnionArea_m2: radius_m and cell_m must be positive and finite");
  }
  if (centres.empty()) return 0.0;
  Eigen::Vector2d lo = centres.front();
  Eigen::Vector2d hi = centres.front();
  for (const Eigen::Vector2d& c : centres) {
    if (!c.allFinite()) throw InvalidArgument("discUnionArea_m2: a centre has a non-finite coordinate");
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  lo.array() -= radius_m;
  hi.array() += radius_m;
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell_m));
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell_m));
  std::vector<char> covered(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), 0);
  const double r2 = radius_m * radius_m;
  const int reach = static_cast<int>(std::ceil(radius_m / cell_m)) + 1;
  for (const Eigen::Vector2d& c : centres) {
    const int cx = static_cast<int>(std::floor((c.x() - lo.x()) / cell_m));
    const int cy = static_cast<int>(std::floor((c.y() - lo.y()) / cell_m));
    for (int iy = std::max(0, cy - reach); iy < std::min(ny, cy + reach + 1); ++iy) {
      for (int ix = std::max(0, cx - reach); ix < std::min(nx, cx + reach + 1); ++ix) {
        const Eigen::Vector2d cell = lo + cell_m * Eigen::Vector2d(ix + 0.5, iy + 0.5);
        if ((cell - c).squaredNorm() <= r2) covered[static_cast<std::size_t>(iy) * nx + ix] = 1;
      }
    }
  }
  std::size_t count = 0;
  for (char v : covered) count += v ? 1 : 0;
  return static_cast<double>(count) * cell_m * cell_m;
}

}  // namespace vgn
