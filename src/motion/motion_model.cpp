#include "view_graph_nav/motion/motion_model.h"

#include <cmath>
#include <string>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/validation.h"

namespace vgn {

namespace {

void requirePose(const char* where, const Pose2& pose) {
  requireFinite(where, "pose.x", pose.x);
  requireFinite(where, "pose.y", pose.y);
  requireFinite(where, "pose.theta", pose.theta);
}

void requireIncrement(const char* where, const OdometryIncrement& increment) {
  requireFinite(where, "increment.rot1_rad", increment.rot1_rad);
  requireFinite(where, "increment.trans_m", increment.trans_m);
  requireFinite(where, "increment.rot2_rad", increment.rot2_rad);
}

}  // namespace

void OdometryMotionModel::validate() const {
  const double alphas[4] = {alpha1, alpha2, alpha3, alpha4};
  for (int i = 0; i < 4; ++i) {
    requireNonNegative("OdometryMotionModel", ("alpha" + std::to_string(i + 1)).c_str(), alphas[i]);
  }
}

OdometryIncrement OdometryIncrement::between(const Pose2& from, const Pose2& to, double min_translation_m) {
  requirePose("OdometryIncrement::between (from)", from);
  requirePose("OdometryIncrement::between (to)", to);
  requireNonNegative("OdometryIncrement::between", "min_translation_m", min_translation_m);
  // Notes §2: δr1 = atan2(Δy, Δx) − θ, δt = |Δ|, δr2 = Δθ − δr1 (δr1 = 0 for a tiny δt).
  const double dx = to.x - from.x;
  const double dy = to.y - from.y;
  OdometryIncrement increment;
  increment.trans_m = std::hypot(dx, dy);
  increment.rot1_rad =
      increment.trans_m < min_translation_m ? 0.0 : wrapAngle(std::atan2(dy, dx) - from.theta);
  increment.rot2_rad = wrapAngle(to.theta - from.theta - increment.rot1_rad);
  return increment;
}

OdometryIncrement OdometryIncrement::fromMotion(const PolarMotion& motion) {
  requireFinite("OdometryIncrement::fromMotion", "motion.turn_rad", motion.turn_rad);
  requireFinite("OdometryIncrement::fromMotion", "motion.distance_m", motion.distance_m);
  // Notes §2: a paper motion decision (ρ, d) is δr1 = ρ, δt = d, δr2 = 0.
  OdometryIncrement increment;
  increment.rot1_rad = motion.turn_rad;
  increment.trans_m = motion.distance_m;
  increment.rot2_rad = 0.0;
  return increment;
}

Pose2 applyIncrement(const Pose2& pose, const OdometryIncrement& increment) {
  const double heading = pose.theta + increment.rot1_rad;
  return {pose.x + increment.trans_m * std::cos(heading), pose.y + increment.trans_m * std::sin(heading),
          wrapAngle(heading + increment.rot2_rad)};
}

Eigen::Vector3d incrementVariances(const OdometryIncrement& increment, const OdometryMotionModel& model) {
  // Notes §2: M = diag(α1·δr1²+α2·δt², α3·δt²+α4·(δr1²+δr2²), α1·δr2²+α2·δt²), all VARIANCES.
  const double r1 = increment.rot1_rad * increment.rot1_rad;
  const double t = increment.trans_m * increment.trans_m;
  const double r2 = increment.rot2_rad * increment.rot2_rad;
  return {model.alpha1 * r1 + model.alpha2 * t, model.alpha3 * t + model.alpha4 * (r1 + r2),
          model.alpha1 * r2 + model.alpha2 * t};
}

Pose2 sampleMotion(const Pose2& pose, const OdometryIncrement& increment, const OdometryMotionModel& model,
                   Random& rng) {
  requirePose("sampleMotion", pose);
  requireIncrement("sampleMotion", increment);
  model.validate();
  // sample_motion_model_odometry (notes §2) with ε(b²) of variance b², i.e. standard deviation √b².
  const Eigen::Vector3d variance = incrementVariances(increment, model);
  OdometryIncrement noisy;
  noisy.rot1_rad = increment.rot1_rad - rng.gaussian(std::sqrt(variance(0)));
  noisy.trans_m = increment.trans_m - rng.gaussian(std::sqrt(variance(1)));
  noisy.rot2_rad = increment.rot2_rad - rng.gaussian(std::sqrt(variance(2)));
  return applyIncrement(pose, noisy);
}

void motionJacobians(const Pose2& pose, const OdometryIncrement& increment, Eigen::Matrix3d* G,
                     Eigen::Matrix3d* V) {
  if (G == nullptr || V == nullptr) throw InvalidArgument("motionJacobians: G and V must not be null");
  // Notes §2, with c = cos(θ+δr1), s = sin(θ+δr1).
  const double c = std::cos(pose.theta + increment.rot1_rad);
  const double s = std::sin(pose.theta + increment.rot1_rad);
  const double t = increment.trans_m;
  *G << 1.0, 0.0, -t * s,
        0.0, 1.0, t * c,
        0.0, 0.0, 1.0;
  *V << -t * s, c, 0.0,
        t * c, s, 0.0,
        1.0, 0.0, 1.0;
}

Eigen::Matrix3d propagateGaussian(Pose2* mean, Eigen::Matrix3d* covariance,
                                  const OdometryIncrement& increment, const OdometryMotionModel& model) {
  if (mean == nullptr || covariance == nullptr) {
    throw InvalidArgument("propagateGaussian: mean and covariance must not be null");
  }
  requirePose("propagateGaussian", *mean);
  requireIncrement("propagateGaussian", increment);
  if (!covariance->allFinite()) throw InvalidArgument("propagateGaussian: covariance must be finite");
  model.validate();
  // Notes §2: C' = G C Gᵀ + V M Vᵀ, Jacobians taken at the prior mean.
  Eigen::Matrix3d G;
  Eigen::Matrix3d V;
  motionJacobians(*mean, increment, &G, &V);
  const Eigen::Matrix3d M = incrementVariances(increment, model).asDiagonal();
  const Eigen::Matrix3d propagated = G * (*covariance) * G.transpose() + V * M * V.transpose();
  *covariance = 0.5 * (propagated + propagated.transpose());  // keep it exactly symmetric
  *mean = applyIncrement(*mean, increment);
  return G;
}

}  // namespace vgn
