// Variance-weighted recalibration of the heading at a node (the planner's `recalibration: fused`).
//
// At a successful homing trial the paper (eq. 15) sets the robot's map heading to φ_n + υ: the node's
// recording heading in the map plus the visual heading offset. υ itself is accurate (0.2–0.3° median at
// the snapshot's place, about 1° 3 cm from it, in the simulated arenas), but φ_n is only as good as the
// robot's heading was when node n was recorded: a node recorded at the end of a chain of route-learning
// legs inherits the chain's odometry drift (≈ 5°/√m of wheel travel for the simulated encoders) until a
// loop to older nodes reaches the embedding. Resetting to such a node copies its error into the robot.
//
// The fused recalibration treats φ_n + υ as a measurement of the heading with variance
// var(φ_n) + var(υ), var(φ_n) being the robot's heading variance when the node was recorded, and the
// robot's own estimate as the prior with the variance it has accumulated since its anchor (the node it
// last stood at, whose variance it inherited, plus the path integrator's heading variance since). When
// the anchor is the target node itself, the two errors are the same error and the measurement replaces
// the prior (the paper's reset).
#pragma once

namespace vgn {

struct FusedHeading {
  double heading_rad = 0.0;    // wrapped to (−π, π]
  double variance_rad2 = 0.0;
  double gain = 1.0;           // weight of the measurement, in [0, 1]
};

// The variance-weighted mean of `prior_rad` (variance `prior_variance_rad2`) and `measured_rad`
// (variance `measured_variance_rad2`) on the circle: prior + K·wrap(measured − prior) with
// K = prior_var / (prior_var + measured_var), variance (1 − K)·prior_var. Both variances zero gives the
// measurement. Throws InvalidArgument on a non-finite angle or a negative or non-finite variance.
FusedHeading fuseHeading(double prior_rad, double prior_variance_rad2, double measured_rad,
                         double measured_variance_rad2);

}  // namespace vgn
