// The residuals of the three embedding objectives (paper §3, notes §3), as templated functors so that
// Ceres' autodiff and the hand-written 2×2 solver of the local relaxation (eq. 19) share one definition.
//   - TripletCost:      eq. 10 for a triplet (i, j, k) with k ≠ i, parameters x_i, x_j, x_k;
//   - GoAndReturnCost:  eq. 10 for a go-and-return triplet {i, j, i}, parameters x_i, x_j (i's block is
//                       passed to Ceres once);
//   - HeadingCost:      eq. 18 as a 1-D periodic residual w·2 sin(r/2), r = φ_j − φ_i − Δω, whose square is
//                       w²‖x_ij − Δx_ij‖² = w²(2 − 2cos r);
//   - Se2Cost:          eq. 9 in g2o's convention e = toVector(Z⁻¹(X_i⁻¹X_j)), weighted by the upper
//                       triangular U with Ω = UᵀU, so that ‖Ue‖² = eᵀΩe.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "view_graph_nav/graph/embedding.h"

namespace ceres {
class CostFunction;
}

namespace vgn {

// Eq. 10, k ≠ i: r = (w_s (s(a, b) − s^m), w_d (d(a, b) − d^m)), a = x_i − x_j, b = x_k − x_j.
struct TripletCost {
  double dot = 0.0, cross = 0.0;        // s^m, d^m
  double dot_weight = 1.0, cross_weight = 1.0;  // 1/σ_s, 1/σ_d

  template <typename T>
  bool operator()(const T* x_i, const T* x_j, const T* x_k, T* residual) const {
    const T ax = x_i[0] - x_j[0], ay = x_i[1] - x_j[1];
    const T bx = x_k[0] - x_j[0], by = x_k[1] - x_j[1];
    residual[0] = dot_weight * (ax * bx + ay * by - dot);
    residual[1] = cross_weight * (ax * by - ay * bx - cross);
    return true;
  }
};

// Eq. 10 for {i, j, i}: a = b = x_i − x_j, so s = |a|² and d ≡ 0 (its residual is a constant −w_d d^m).
struct GoAndReturnCost {
  double dot = 0.0, cross = 0.0;
  double dot_weight = 1.0, cross_weight = 1.0;

  template <typename T>
  bool operator()(const T* x_i, const T* x_j, T* residual) const {
    const T ax = x_i[0] - x_j[0], ay = x_i[1] - x_j[1];
    residual[0] = dot_weight * (ax * ax + ay * ay - dot);
    residual[1] = cross_weight * (T(0.0) * ax - cross);
    return true;
  }
};

// Extension (EmbeddingOptions::leg_length_terms): r = w (|x_j − x_i|² − |t|²), w = 1/σ with
// σ² = 4tᵀΣt + 2 tr(Σ²), the exact variance of |t|² for t ~ N(t̄, Σ).
struct LegLengthCost {
  double length2 = 0.0;  // |t|² [m²]
  double weight = 1.0;   // 1/σ [1/m²]

  template <typename T>
  bool operator()(const T* x_i, const T* x_j, T* residual) const {
    const T dx = x_j[0] - x_i[0], dy = x_j[1] - x_i[1];
    residual[0] = weight * (dx * dx + dy * dy - length2);
    return true;
  }
};

// Eq. 18 with the weight 1/σ² of the notes §3: r = w · 2 sin((φ_j − φ_i − Δω)/2), w = 1/σ.
struct HeadingCost {
  double delta = 0.0;   // Δω_ij [rad]
  double weight = 1.0;  // 1/σ_Δω

  template <typename T>
  bool operator()(const T* phi_i, const T* phi_j, T* residual) const {
    using std::sin;
    residual[0] = weight * 2.0 * sin(0.5 * (phi_j[0] - phi_i[0] - delta));
    return true;
  }
};

// Wraps an autodiff scalar to (−π, π] by subtracting a multiple of 2π chosen on its value.
inline double scalarPart(double v) { return v; }
template <typename J>
double scalarPart(const J& v) {
  return v.a;
}
template <typename T>
T wrapAngleT(const T& a) {
  const double turns = std::ceil((scalarPart(a) - kPi) / kTwoPi);
  return a - turns * kTwoPi;
}

// Eq. 9 (typos fixed, notes §5) in g2o's convention. Parameters: (x, y, θ) of i and of j.
struct Se2Cost {
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();     // Z = ΔP_ij
  Eigen::Matrix3d sqrt_information = Eigen::Matrix3d::Identity();  // U, Ω = UᵀU

  template <typename T>
  bool operator()(const T* p_i, const T* p_j, T* residual) const {
    using std::cos;
    using std::sin;
    const T dx = p_j[0] - p_i[0], dy = p_j[1] - p_i[1];
    const T ci = cos(p_i[2]), si = sin(p_i[2]);
    // R_iᵀ(p_j − p_i) − t_ij, then rotated into Z's frame by R(dθ)ᵀ.
    const T lx = ci * dx + si * dy - delta.x();
    const T ly = -si * dx + ci * dy - delta.y();
    const double cz = std::cos(delta.z()), sz = std::sin(delta.z());
    T e[3];
    e[0] = cz * lx + sz * ly;
    e[1] = -sz * lx + cz * ly;
    e[2] = wrapAngleT(T(p_j[2] - p_i[2] - delta.z()));
    for (int r = 0; r < 3; ++r) {
      residual[r] =
          sqrt_information(r, 0) * e[0] + sqrt_information(r, 1) * e[1] + sqrt_information(r, 2) * e[2];
    }
    return true;
  }
};

// The functors for a measurement, with weights from its (floored) variances.
TripletCost makeTripletCost(const TripletMeasurement& m, const EmbeddingOptions& options = {});
GoAndReturnCost makeGoAndReturnCost(const TripletMeasurement& m, const EmbeddingOptions& options = {});
HeadingCost makeHeadingCost(const HeadingMeasurement& m, const EmbeddingOptions& options = {});
// Its variance is floored by options.dot_variance_floor.
LegLengthCost makeLegLengthCost(const PoseRelation& relation, const EmbeddingOptions& options = {});
// Throws InvalidArgument when the covariance is not symmetric positive-definite.
Se2Cost makeSe2Cost(const PoseRelation& relation);

// The upper-triangular U with UᵀU = Ω (Cholesky factor transposed). Throws InvalidArgument when Ω is
// not positive-definite.
Eigen::Matrix3d upperSqrtInformation(const Eigen::Matrix3d& information);

// g2o's SE(2) error e = toVector(Z⁻¹(X_i⁻¹X_j)), angle wrapped, unweighted.
Eigen::Vector3d se2Error(const Pose2& pose_i, const Pose2& pose_j, const Pose2& delta);
// χ² = Σ eᵀΩe over the graph's pose relations at its current poses (Ω = covariance⁻¹).
double se2Chi2(const ViewGraph& graph);

// Ceres cost functions (caller owns; pass to a Problem, which takes ownership): the triplet and
// leg-length ones with hand-written Jacobians (checked against autodiff in test_embedding_costs), the
// heading and SE(2) ones by autodiff.
ceres::CostFunction* newTripletCostFunction(const TripletMeasurement& m, const EmbeddingOptions& options);
ceres::CostFunction* newHeadingCostFunction(const HeadingMeasurement& m, const EmbeddingOptions& options);
ceres::CostFunction* newSe2CostFunction(const PoseRelation& relation);
ceres::CostFunction* newLegLengthCostFunction(const PoseRelation& relation, const EmbeddingOptions& options);

}  // namespace vgn
