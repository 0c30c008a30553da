// Planar geometry: poses in SE(2), angle wrapping and the paper's motion operator (eq. 3).
// REP-103: x forward, y left, angles counter-clockwise positive, metres and radians.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace vgn {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

// Wraps an angle to (-pi, pi].
double wrapAngle(double angle_rad);

// Converts degrees to radians and back.
constexpr double degToRad(double deg) { return deg * kPi / 180.0; }
constexpr double radToDeg(double rad) { return rad * 180.0 / kPi; }

// A pose (x, y, theta) in some frame; theta is the heading, kept wrapped by the operations below.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;

  Eigen::Vector2d position() const { return {x, y}; }
  Eigen::Vector3d vector() const { return {x, y, theta}; }
  static Pose2 fromVector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
};

// SE(2) composition a ⊕ b: b expressed in a's frame, result in a's parent frame.
Pose2 compose(const Pose2& a, const Pose2& b);
// SE(2) inverse.
Pose2 inverse(const Pose2& a);
// Relative pose of b in the frame of a: a⁻¹ ⊕ b.
Pose2 between(const Pose2& a, const Pose2& b);
// A point given in the frame of `frame`, expressed in the frame's parent.
Eigen::Vector2d transformPoint(const Pose2& frame, const Eigen::Vector2d& point);
// Rotation matrix R(theta).
Eigen::Matrix2d rotation(double theta_rad);

// The paper's egocentric polar motion decision p = (rotation, translation) (eq. 1). The paper calls the
// rotation ρ; code says `turn_rad` to avoid the clash with the warping distance ratio.
struct PolarMotion {
  double turn_rad = 0.0;
  double distance_m = 0.0;
};

// Eq. 3 with the printed typo corrected (the heading adds the turn once, not φ_t twice):
//   x' = x + d cos(θ + turn), y' = y + d sin(θ + turn), θ' = θ + turn.
Pose2 applyMotion(const Pose2& pose, const PolarMotion& motion);

// Area of the union of the discs of radius `radius_m` around `centres`, on a grid of `cell_m` cells
// (a cell counts when its centre lies in a disc; error O(cell_m · perimeter)). 0 without centres.
// Throws InvalidArgument unless 0 < cell_m and 0 < radius_m.
double discUnionArea_m2(const std::vector<Eigen::Vector2d>& centres, double radius_m, double cell_m);

}  // namespace vgn
