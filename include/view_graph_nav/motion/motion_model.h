// The odometry motion model of Thrun, Burgard & Fox 2005 (sample_motion_model_odometry) and its
// first-order Gaussian propagation (notes §2). The noise terms are VARIANCES: ε(b²) is a zero-mean
// normal with variance b² (ROS 1 amcl passed b² as a standard deviation, ros-planning/navigation#20).
#pragma once

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/random.h"

namespace vgn {

struct OdometryMotionModel {
  double alpha1 = 0.01;   // rotation variance per squared rotation       [rad²/rad²]
  double alpha2 = 0.05;   // rotation variance per squared translation    [rad²/m²]
  double alpha3 = 0.01;   // translation variance per squared translation [m²/m²]
  double alpha4 = 1e-4;   // translation variance per squared rotation    [m²/rad²]

  // Throws InvalidArgument naming the first alpha that is negative or not finite.
  void validate() const;
};

// A motion as rotate (rot1), translate (trans), rotate (rot2).
struct OdometryIncrement {
  double rot1_rad = 0.0;
  double trans_m = 0.0;
  double rot2_rad = 0.0;

  // The increment that takes `from` to `to`; rot1 is set to 0 when the translation is below
  // `min_translation_m` (the direction of a tiny translation is meaningless).
  static OdometryIncrement between(const Pose2& from, const Pose2& to, double min_translation_m = 0.01);
  // The paper's motion decision (turn, distance): rot1 = turn, trans = distance, rot2 = 0.
  static OdometryIncrement fromMotion(const PolarMotion& motion);
};

// The pose reached by applying the increment exactly.
Pose2 applyIncrement(const Pose2& pose, const OdometryIncrement& increment);

// Variances of the three noise terms, M = diag(α1·r1²+α2·t², α3·t²+α4·(r1²+r2²), α1·r2²+α2·t²).
Eigen::Vector3d incrementVariances(const OdometryIncrement& increment, const OdometryMotionModel& model);

// One sample of the noisy motion (sample_motion_model_odometry with variances).
Pose2 sampleMotion(const Pose2& pose, const OdometryIncrement& increment, const OdometryMotionModel& model,
                   Random& rng);

// Jacobians of applyIncrement at (pose, increment): G with respect to the pose, V with respect to
// (rot1, trans, rot2).
void motionJacobians(const Pose2& pose, const OdometryIncrement& increment, Eigen::Matrix3d* G, Eigen::Matrix3d* V);

// Propagates a Gaussian through the motion: mean' = applyIncrement(mean), C' = G C Gᵀ + V M Vᵀ.
// Returns G (needed for cross-covariances along a path: Cov(P_j, P_k) = C_j Φᵀ with Φ = ∏ G).
Eigen::Matrix3d propagateGaussian(Pose2* mean, Eigen::Matrix3d* covariance, const OdometryIncrement& increment,
                                  const OdometryMotionModel& model);

}  // namespace vgn
