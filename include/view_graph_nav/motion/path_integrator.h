// Path integration from odometry increments: the pose (exact arc integration) and its covariance
// (the motion model of motion_model.h). Used by the odometry node for the global estimate and, reset
// at a node, as the relative path integrator whose covariance is that of the relative motion.
//
// The Thrun model's variances grow with the squared increment, so applying it to every 10 ms encoder
// reading would make the covariance depend on the encoder rate (and vanish as the rate grows). The
// integrator therefore applies it to motion *segments*: a segment is closed once it has covered
// `segment_length_m` or turned `segment_angle_rad`; the covariance reported at any time is that of
// the closed segments propagated through the open one.
#pragma once

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/motion/diff_drive.h"
#include "view_graph_nav/motion/motion_model.h"

namespace vgn {

class YamlReader;  // core/yaml_params.h

struct PathIntegratorOptions {
  OdometryMotionModel model;
  double segment_length_m = 0.05;
  double segment_angle_rad = 0.35;

  // Throws InvalidArgument naming the offending field.
  void validate() const;
};

// Reads the motion-model keys alpha1..alpha4, segment_length_m and segment_angle_deg of r over
// *integrator; other keys of r are the caller's (so the odometry node's YAML can be read into it).
void parseMotionModelKeys(const YamlReader& r, PathIntegratorOptions* integrator);
// The same for a motion_model section of another node's options: the section is the odometry node's
// parameter set, so its other keys are accepted by YamlReader::finish() (marked read).
void parseMotionModelSection(const YamlReader& section, PathIntegratorOptions* integrator);

class PathIntegrator {
 public:
  explicit PathIntegrator(const PathIntegratorOptions& options = {});

  // Restarts at `pose` with covariance `covariance` (zero by default: a relative integrator).
  void reset(const Pose2& pose = {}, const Eigen::Matrix3d& covariance = Eigen::Matrix3d::Zero());

  // Adds a body-frame increment. Throws InvalidArgument on a non-finite value (state unchanged).
  void addIncrement(const BodyIncrement& increment);

  Pose2 pose() const { return pose_; }
  Eigen::Matrix3d covariance() const;
  // Φ = ∏ G since the last reset() or mark(); Cov(P_mark, P_now) = C_mark Φᵀ.
  Eigen::Matrix3d transitionSinceMark() const;
  // Closes the open segment and remembers the current state as the reference for
  // transitionSinceMark() (so a mark always sits on a segment boundary).
  void mark();
  // Total path length travelled since reset (sum of |ds|).
  double distanceTravelled_m() const { return distance_m_; }

  const PathIntegratorOptions& options() const { return options_; }

 private:
  void closeSegment();

  PathIntegratorOptions options_;
  Pose2 pose_;
  Pose2 segment_start_;
  Eigen::Matrix3d segment_start_covariance_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d transition_closed_ = Eigen::Matrix3d::Identity();  // ∏ G of closed segments since mark
  double segment_length_m_ = 0.0;
  double segment_turn_rad_ = 0.0;
  double distance_m_ = 0.0;
};

}  // namespace vgn
