#include "view_graph_nav/motion/path_integrator.h"

#include <cmath>
#include <string>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/core/validation.h"

namespace vgn {

namespace {

// Below this chord the direction of a segment's translation is not resolved by the encoders
// (1e-4 m ≈ 1.2 ticks at 12 ticks/mm), so δr1 is set to 0 and the turn is all δr2. The notes' 1 cm
// (§2) is meant for whole odometry steps; a segment is at most a few cm and the open one is often
// shorter than 1 cm, and zeroing δr1 there would let the decomposition miss the segment's end pose
// (a position error of δt·|δr1|) and make the covariance jump when the chord crosses 1 cm.
constexpr double kSegmentMinTranslation_m = 1e-4;

// A segment closes when its length or turn reaches the limit up to this relative tolerance, so that
// e.g. five increments of 0.01 m close a 0.05 m segment despite rounding (0.01·5 < 0.05 in doubles).
constexpr double kCloseTolerance = 1e-9;

// The rotate-translate-rotate decomposition of one segment (notes §2). A segment driven backwards
// has atan2(Δy, Δx) − θ ≈ ±π, which the plain decomposition turns into two half turns and a rotation
// variance of α1·π² per segment; it is written instead as a negative translation with |δr1| ≤ π/2.
// applyIncrement, the Jacobians (through δt·cos, δt·sin) and the variances (through δt²) all accept
// the sign, so the end pose and G are unchanged by this choice.
OdometryIncrement segmentIncrement(const Pose2& start, const Pose2& end) {
  OdometryIncrement increment = OdometryIncrement::between(start, end, kSegmentMinTranslation_m);
  if (std::abs(increment.rot1_rad) > 0.5 * kPi) {
    increment.rot1_rad = wrapAngle(increment.rot1_rad + kPi);
    increment.trans_m = -increment.trans_m;
    increment.rot2_rad = wrapAngle(end.theta - start.theta - increment.rot1_rad);
  }
  return increment;
}

}  // namespace

void PathIntegratorOptions::validate() const {
  model.validate();
  requirePositive("PathIntegratorOptions", "segment_length_m", segment_length_m);
  requirePositive("PathIntegratorOptions", "segment_angle_rad", segment_angle_rad);
  // A segment's net turn is wrapped to (−π, π]; a longer segment could alias a full turn to none.
  if (segment_angle_rad > kPi) {
    throwExpected("PathIntegratorOptions", "segment_angle_rad", "at most pi", formatNumber(segment_angle_rad));
  }
}

PathIntegrator::PathIntegrator(const PathIntegratorOptions& options) : options_(options) {
  options_.validate();
  reset();
}

void PathIntegrator::reset(const Pose2& pose, const Eigen::Matrix3d& covariance) {
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta)) {
    throw InvalidArgument("PathIntegrator::reset: pose must be finite, got (" + formatNumber(pose.x) + ", " +
                          formatNumber(pose.y) + ", " + formatNumber(pose.theta) + ")");
  }
  if (!covariance.allFinite()) throw InvalidArgument("PathIntegrator::reset: covariance must be finite");
  pose_ = {pose.x, pose.y, wrapAngle(pose.theta)};
  segment_start_ = pose_;
  segment_start_covariance_ = covariance;
  transition_closed_.setIdentity();
  segment_length_m_ = 0.0;
  segment_turn_rad_ = 0.0;
  distance_m_ = 0.0;
}

void PathIntegrator::addIncrement(const BodyIncrement& increment) {
  if (!std::isfinite(increment.ds_m) || !std::isfinite(increment.dtheta_rad)) {
    throw InvalidArgument("PathIntegrator::addIncrement: increment must be finite, got ds_m = " +
                          formatNumber(increment.ds_m) + ", dtheta_rad = " +
                          formatNumber(increment.dtheta_rad));
  }
  // The mean is integrated exactly, increment by increment; only the covariance uses segments.
  pose_ = integrateArc(pose_, increment);
  segment_length_m_ += std::abs(increment.ds_m);
  segment_turn_rad_ += std::abs(increment.dtheta_rad);
  distance_m_ += std::abs(increment.ds_m);
  if (segment_length_m_ >= options_.segment_length_m * (1.0 - kCloseTolerance) ||
      segment_turn_rad_ >= options_.segment_angle_rad * (1.0 - kCloseTolerance)) {
    closeSegment();
  }
}

Eigen::Matrix3d PathIntegrator::covariance() const {
  // The closed segments' covariance propagated through the open segment (notes §2).
  Pose2 mean = segment_start_;
  Eigen::Matrix3d covariance = segment_start_covariance_;
  propagateGaussian(&mean, &covariance, segmentIncrement(segment_start_, pose_), options_.model);
  return covariance;
}

Eigen::Matrix3d PathIntegrator::transitionSinceMark() const {
  // Φ = G_open · ∏ G_closed (later segments on the left), notes §2: Cov(P_mark, P_now) = C_mark Φᵀ.
  Eigen::Matrix3d G_open;
  Eigen::Matrix3d V_open;
  motionJacobians(segment_start_, segmentIncrement(segment_start_, pose_), &G_open, &V_open);
  return G_open * transition_closed_;
}

void PathIntegrator::mark() {
  closeSegment();
  transition_closed_.setIdentity();
}

void PathIntegrator::closeSegment() {
  if (segment_length_m_ == 0.0 && segment_turn_rad_ == 0.0) return;  // nothing travelled since
  Pose2 mean = segment_start_;
  const Eigen::Matrix3d G = propagateGaussian(&mean, &segment_start_covariance_,
                                              segmentIncrement(segment_start_, pose_), options_.model);
  transition_closed_ = G * transition_closed_;
  segment_start_ = pose_;  // the exactly integrated pose, not the decomposition's `mean`
  segment_length_m_ = 0.0;
  segment_turn_rad_ = 0.0;
}

void parseMotionModelKeys(const YamlReader& r, PathIntegratorOptions* integrator) {
  OdometryMotionModel& m = integrator->model;
  m.alpha1 = r.nonNegativeDouble("alpha1", m.alpha1);
  m.alpha2 = r.nonNegativeDouble("alpha2", m.alpha2);
  m.alpha3 = r.nonNegativeDouble("alpha3", m.alpha3);
  m.alpha4 = r.nonNegativeDouble("alpha4", m.alpha4);
  integrator->segment_length_m = r.positiveDouble("segment_length_m", integrator->segment_length_m);
  integrator->segment_angle_rad =
      degToRad(r.positiveDouble("segment_angle_deg", radToDeg(integrator->segment_angle_rad)));
}

void parseMotionModelSection(const YamlReader& section, PathIntegratorOptions* integrator) {
  parseMotionModelKeys(section, integrator);
  section.markAllRead();
}

}  // namespace vgn
