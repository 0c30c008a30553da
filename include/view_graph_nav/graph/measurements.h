// Measurements of the view graph built from odometry and vision (paper eqs 10 and 20; notes §5): odometry
// legs and their added noise, triplets from two legs or from pose relations (covariance propagated
// through the composition), the vision relation of a warping result, and the landmark radius R from
// odometry. Shared by the trajectory-reconstruction experiment and the exploration front end.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/graph/view_graph.h"

namespace vgn {

// An odometry relation between consecutive nodes `from` → `to` = from + 1: the pose of `to` in the frame of
// `from`, with the paper's noise added, and its covariance (integrator + added noise).
struct OdometryLeg {
  NodeId from = -1;
  NodeId to = -1;
  Pose2 delta;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d noise_covariance = Eigen::Matrix3d::Zero();  // the added part
  double distance_m() const { return delta.position().norm(); }  // d^odo of eq. 20a
};

// The warping between the stored snapshots of a (home) and b (current).
struct VisionMeasurement {
  NodeId a = -1;
  NodeId b = -1;
  double alpha_rad = 0.0;   // bearing of b seen from a, in a's frame
  double psi_rad = 0.0;     // heading of b minus heading of a
  double lambda = 0.0;      // ρ* (distance / R)
  double similarity = 0.0;
};

// The noise of a vision relation (visionRelation).
struct VisionRelationNoise {
  double bearing_sigma_deg = 7.0;        // σ_β of the direction
  double distance_sigma_fraction = 0.3;  // σ_d / d of the distance
  double rotation_sigma_deg = 5.0;       // σ of the rotation ψ
  double min_position_sigma_m = 0.005;   // floor on the position standard deviations
};

// The pose relation of an odometry leg (delta and covariance).
PoseRelation legRelation(const OdometryLeg& leg);

// An odometry leg from → to: `raw` and its covariance plus the paper's extra noise of footnote 6 (σ =
// fraction·d on x and y, fraction·|Δθ| on θ), drawn from `rng`, with the covariance inflated by it.
OdometryLeg noisyLeg(NodeId from, NodeId to, const Pose2& raw, const Eigen::Matrix3d& raw_covariance,
                     double noise_fraction, Random& rng);

// The triplet (i, j, k) of two consecutive legs i → j → k measured independently (e.g. two `move`
// goals, each with its own relative path integrator), covariance propagated through the composition.
TripletMeasurement tripletFromLegs(const OdometryLeg& first, const OdometryLeg& second);

// Eq. 20a: R = d^odo / λ. Throws InvalidArgument unless d ≥ 0 and λ > 0 (both finite).
double landmarkRadiusFromOdometry(double odometry_distance_m, double lambda);

// An odometry edge with the warping λ between its end nodes (the input of eq. 20b).
struct ScaledEdge {
  NodeId a = -1;
  NodeId b = -1;
  double odometry_distance_m = 0.0;
  double lambda = 0.0;
};

// Eq. 20b (corrected, notes §5): R_ab = mean over the edges e incident to a or b, except {a, b} itself and
// edges with λ_e < min_lambda, of R_e = d_e^odo / λ_e. Empty when no edge qualifies.
std::optional<double> linkLandmarkRadius(const std::vector<ScaledEdge>& edges, NodeId a, NodeId b,
                                         double min_lambda);

// The pose relation a → b of a vision measurement with landmark radius R: Δx = λR(cos α, sin α) in a's
// frame, Δθ = ψ; covariance σ_d = fraction·d along, d·σ_β across (both floored), σ_ψ² for the heading,
// where d is reference_distance_m when positive and λR otherwise.
PoseRelation visionRelation(const VisionMeasurement& m, double landmark_radius_m, const VisionRelationNoise& noise,
                            double reference_distance_m = -1.0);

// Triplets from pose relations with independent errors: for every node j and every pair of relations
// joining j to i and to k (i ≠ k, i < k), the triplet (i, j, k) with the covariance propagated through the
// composition (numerical Jacobian). Pairs for which `skip(i, j, k)` is true are left out.
std::vector<TripletMeasurement> tripletsFromRelations(const std::vector<PoseRelation>& relations,
                                                      const std::function<bool(NodeId, NodeId, NodeId)>& skip = {});

// Positions of j and k in i's frame from the relation r_ij joining i and j (its delta replaced by v_ij) and
// r_jk joining j and k (delta v_jk); each relation may point either way.
Eigen::Vector4d tripletPositions(const PoseRelation& r_ij, const Eigen::Vector3d& v_ij, const PoseRelation& r_jk,
                                 const Eigen::Vector3d& v_jk, NodeId i, NodeId j);

// The covariance of tripletPositions for independent relation covariances c_ij and c_jk, through its
// 4×6 Jacobian (central differences); symmetrised.
Eigen::Matrix4d propagateTripletCovariance(const PoseRelation& r_ij, const Eigen::Matrix3d& c_ij,
                                           const PoseRelation& r_jk, const Eigen::Matrix3d& c_jk, NodeId i, NodeId j);

}  // namespace vgn
