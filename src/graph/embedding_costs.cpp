// Triplet observables and their variances (eqs 11–14, notes §3), the residual functors' weights, the
// Ceres cost functions, and the objectives Q_p (eq. 10), Q_r (eq. 18) and the SE(2) χ² (eq. 9).
#include "view_graph_nav/graph/embedding_costs.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <ceres/autodiff_cost_function.h>
#include <ceres/sized_cost_function.h>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

enum QuadraticForm { kDotForm, kCrossForm };

// tr((A C)²) for s = zᵀA_s z or d = zᵀA_d z, z = (x_j, y_j, x_k, y_k).
double secondOrderTerm(QuadraticForm form, const Eigen::Matrix4d& covariance) {
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  if (form == kDotForm) {
    a(0, 0) = a(1, 1) = 1.0;
    a(0, 2) = a(2, 0) = a(1, 3) = a(3, 1) = -0.5;
  } else {
    a(1, 2) = a(2, 1) = 0.5;
    a(0, 3) = a(3, 0) = -0.5;
  }
  const Eigen::Matrix4d ac = a * covariance;
  return (ac * ac).trace();
}

// Hand-written Jacobians of the position residuals (the functors in embedding_costs.h give the values):
// on intel the Jacobian evaluations of the extended batch were a sixth of its time under autodiff.
// a = x_i − x_j, b = x_k − x_j: ∂s/∂x_i = b, ∂s/∂x_k = a, ∂d/∂x_i = (b_y, −b_x), ∂d/∂x_k = (−a_y, a_x),
// and ∂/∂x_j = −(∂/∂x_i + ∂/∂x_k). Blocks row-major (residual × coordinate).
class TripletCostFunction final : public ceres::SizedCostFunction<2, 2, 2, 2> {
 public:
  explicit TripletCostFunction(const TripletCost& cost) : cost_(cost) {}
  bool Evaluate(double const* const* p, double* residual, double** jacobians) const override {
    cost_(p[0], p[1], p[2], residual);
    if (jacobians == nullptr) return true;
    const double ax = p[0][0] - p[1][0], ay = p[0][1] - p[1][1];
    const double bx = p[2][0] - p[1][0], by = p[2][1] - p[1][1];
    const double ws = cost_.dot_weight, wd = cost_.cross_weight;
    const double di[4] = {ws * bx, ws * by, wd * by, -wd * bx};
    const double dk[4] = {ws * ax, ws * ay, -wd * ay, wd * ax};
    for (int e = 0; e < 4; ++e) {
      if (jacobians[0] != nullptr) jacobians[0][e] = di[e];
      if (jacobians[1] != nullptr) jacobians[1][e] = -(di[e] + dk[e]);
      if (jacobians[2] != nullptr) jacobians[2][e] = dk[e];
    }
    return true;
  }

 private:
  TripletCost cost_;
};

// {i, j, i}: ∂s/∂x_i = 2a = −∂s/∂x_j; the cross residual is constant.
class GoAndReturnCostFunction final : public ceres::SizedCostFunction<2, 2, 2> {
 public:
  explicit GoAndReturnCostFunction(const GoAndReturnCost& cost) : cost_(cost) {}
  bool Evaluate(double const* const* p, double* residual, double** jacobians) const override {
    cost_(p[0], p[1], residual);
    if (jacobians == nullptr) return true;
    const double g[4] = {2.0 * cost_.dot_weight * (p[0][0] - p[1][0]), 2.0 * cost_.dot_weight * (p[0][1] - p[1][1]),
                         0.0, 0.0};
    for (int e = 0; e < 4; ++e) {
      if (jacobians[0] != nullptr) jacobians[0][e] = g[e];
      if (jacobians[1] != nullptr) jacobians[1][e] = -g[e];
    }
    return true;
  }

 private:
  GoAndReturnCost cost_;
};

// r = w (|x_j − x_i|² − |t|²): ∂r/∂x_j = 2w (x_j − x_i) = −∂r/∂x_i.
class LegLengthCostFunction final : public ceres::SizedCostFunction<1, 2, 2> {
 public:
  explicit LegLengthCostFunction(const LegLengthCost& cost) : cost_(cost) {}
  bool Evaluate(double const* const* p, double* residual, double** jacobians) const override {
    cost_(p[0], p[1], residual);
    if (jacobians == nullptr) return true;
    const double gx = 2.0 * cost_.weight * (p[1][0] - p[0][0]), gy = 2.0 * cost_.weight * (p[1][1] - p[0][1]);
    if (jacobians[0] != nullptr) {
      jacobians[0][0] = -gx;
      jacobians[0][1] = -gy;
    }
    if (jacobians[1] != nullptr) {
      jacobians[1][0] = gx;
      jacobians[1][1] = gy;
    }
    return true;
  }

 private:
  LegLengthCost cost_;
};

}  // namespace

TripletObservables tripletObservables(const TripletMeasurement& m, const EmbeddingOptions& options) {
  // a = x_i − x_j = −x_j, b = x_k − x_j with x_i = 0 (the triplet is measured in i's frame).
  const Eigen::Vector2d a = -m.x_j;
  const Eigen::Vector2d b = m.x_k - m.x_j;
  TripletObservables o;
  o.dot = a.dot(b);
  o.cross = a.x() * b.y() - a.y() * b.x();
  // First-order variances (notes §3) over the 4×4 joint covariance of (x_j, y_j, x_k, y_k), including
  // the cross-covariance C_jk; with C_jk = 0 they reduce to eqs 12 (σ_{x_j y_j}, typo fixed) and 14.
  //   ∇_j s = 2x_j − x_i − x_k, ∇_k s = x_i − x_j;
  //   ∇_j d = (y_i − y_k, x_k − x_i), ∇_k d = (y_j − y_i, x_i − x_j), all at x_i = 0.
  const double xj = m.x_j.x(), yj = m.x_j.y(), xk = m.x_k.x(), yk = m.x_k.y();
  const Eigen::Vector4d grad_s(2.0 * xj - xk, 2.0 * yj - yk, -xj, -yj);
  const Eigen::Vector4d grad_d(-yk, xk, yj, -xj);
  double var_s = grad_s.dot(m.covariance * grad_s);
  double var_d = grad_d.dot(m.covariance * grad_d);
  if (options.second_order_variance) {
    // s = zᵀA_s z, d = zᵀA_d z with z = (x_j, y_j, x_k, y_k); for z ~ N(μ, C) the exact variance is
    // 4μᵀACAμ (= the first-order term above) + 2 tr(ACAC).
    var_s += 2.0 * secondOrderTerm(kDotForm, m.covariance);
    var_d += 2.0 * secondOrderTerm(kCrossForm, m.covariance);
  }
  if (options.measurement_variance_floor && !options.second_order_variance) {
    // The exact variance of the quadratic form at the measured vectors: first-order term + 2 tr((AC)²).
    var_s += 2.0 * secondOrderTerm(kDotForm, m.covariance);
    var_d += 2.0 * secondOrderTerm(kCrossForm, m.covariance);
  }
  o.dot_variance = std::max(var_s, options.dot_variance_floor);
  o.cross_variance = std::max(var_d, options.cross_variance_floor);
  return o;
}

TripletCost makeTripletCost(const TripletMeasurement& m, const EmbeddingOptions& options) {
  const TripletObservables o = tripletObservables(m, options);
  TripletCost c;
  c.dot = o.dot;
  c.cross = o.cross;
  c.dot_weight = 1.0 / std::sqrt(o.dot_variance);
  c.cross_weight = 1.0 / std::sqrt(o.cross_variance);
  return c;
}

GoAndReturnCost makeGoAndReturnCost(const TripletMeasurement& m, const EmbeddingOptions& options) {
  const TripletObservables o = tripletObservables(m, options);
  GoAndReturnCost c;
  c.dot = o.dot;
  c.cross = o.cross;
  c.dot_weight = 1.0 / std::sqrt(o.dot_variance);
  c.cross_weight = 1.0 / std::sqrt(o.cross_variance);
  return c;
}

HeadingCost makeHeadingCost(const HeadingMeasurement& m, const EmbeddingOptions& options) {
  HeadingCost c;
  c.delta = m.delta_rad;
  c.weight = 1.0 / std::sqrt(std::max(m.variance_rad2, options.heading_variance_floor));
  return c;
}

LegLengthCost makeLegLengthCost(const PoseRelation& relation, const EmbeddingOptions& options) {
  const Eigen::Vector2d t = relation.delta.position();
  const Eigen::Matrix2d sigma = relation.covariance.topLeftCorner<2, 2>();
  const double variance = 4.0 * t.dot(sigma * t) + 2.0 * (sigma * sigma).trace();
  LegLengthCost c;
  c.length2 = t.squaredNorm();
  c.weight = 1.0 / std::sqrt(std::max(variance, options.dot_variance_floor));
  return c;
}

Eigen::Matrix3d upperSqrtInformation(const Eigen::Matrix3d& information) {
  Eigen::LLT<Eigen::Matrix3d> llt(information);
  if (llt.info() != Eigen::Success || !information.allFinite()) {
    throw InvalidArgument("upperSqrtInformation: information matrix is not positive-definite");
  }
  // Ω = L Lᵀ, so U = Lᵀ gives UᵀU = Ω and ‖Ue‖² = eᵀΩe (not L, the pose_graph_2d example's mistake).
  return llt.matrixU();
}

Se2Cost makeSe2Cost(const PoseRelation& relation) {
  std::string why;
  if (!isSymmetricPositiveDefinite(relation.covariance, &why)) {
    throw InvalidArgument("makeSe2Cost: pose relation " + std::to_string(relation.from) + "->" +
                          std::to_string(relation.to) + ": covariance " + why);
  }
  Se2Cost c;
  c.delta = relation.delta.vector();
  c.sqrt_information = upperSqrtInformation(relation.covariance.inverse());
  return c;
}

Eigen::Vector3d se2Error(const Pose2& pose_i, const Pose2& pose_j, const Pose2& delta) {
  const Pose2 e = between(delta, between(pose_i, pose_j));  // Z⁻¹ (X_i⁻¹ X_j), angle wrapped
  return e.vector();
}

double se2Chi2(const ViewGraph& graph) {
  double chi2 = 0.0;
  for (const PoseRelation& r : graph.poseRelations()) {
    const Eigen::Vector3d e = se2Error(graph.node(r.from).pose, graph.node(r.to).pose, r.delta);
    chi2 += e.dot(r.covariance.ldlt().solve(e));
  }
  return chi2;
}

double positionObjective(const ViewGraph& graph, const EmbeddingOptions& options) {
  // Q_p of eq. 10: Σ (s − s^m)²/σ_s² + (d − d^m)²/σ_d².
  double q = 0.0;
  double r[2];
  for (const TripletMeasurement& m : graph.triplets()) {
    const Eigen::Vector2d xi = graph.node(m.i).pose.position();
    const Eigen::Vector2d xj = graph.node(m.j).pose.position();
    if (m.k == m.i) {
      makeGoAndReturnCost(m, options)(xi.data(), xj.data(), r);
    } else {
      const Eigen::Vector2d xk = graph.node(m.k).pose.position();
      makeTripletCost(m, options)(xi.data(), xj.data(), xk.data(), r);
    }
    q += r[0] * r[0] + r[1] * r[1];
  }
  if (options.leg_length_terms) {
    for (const PoseRelation& p : graph.poseRelations()) {
      const Eigen::Vector2d xi = graph.node(p.from).pose.position();
      const Eigen::Vector2d xj = graph.node(p.to).pose.position();
      makeLegLengthCost(p, options)(xi.data(), xj.data(), r);
      q += r[0] * r[0];
    }
  }
  return q;
}

double headingObjective(const ViewGraph& graph, const EmbeddingOptions& options) {
  // Q_r of eq. 18 with weights 1/σ²: Σ (2 − 2cos(φ_j − φ_i − Δω))/σ².
  double q = 0.0;
  double r;
  for (const HeadingMeasurement& m : graph.headings()) {
    const double phi_i = graph.node(m.from).pose.theta, phi_j = graph.node(m.to).pose.theta;
    makeHeadingCost(m, options)(&phi_i, &phi_j, &r);
    q += r * r;
  }
  return q;
}

ceres::CostFunction* newTripletCostFunction(const TripletMeasurement& m, const EmbeddingOptions& options) {
  if (m.k == m.i) return new GoAndReturnCostFunction(makeGoAndReturnCost(m, options));
  return new TripletCostFunction(makeTripletCost(m, options));
}

ceres::CostFunction* newHeadingCostFunction(const HeadingMeasurement& m, const EmbeddingOptions& options) {
  return new ceres::AutoDiffCostFunction<HeadingCost, 1, 1, 1>(new HeadingCost(makeHeadingCost(m, options)));
}

ceres::CostFunction* newLegLengthCostFunction(const PoseRelation& relation, const EmbeddingOptions& options) {
  return new LegLengthCostFunction(makeLegLengthCost(relation, options));
}

ceres::CostFunction* newSe2CostFunction(const PoseRelation& relation) {
  return new ceres::AutoDiffCostFunction<Se2Cost, 3, 3, 3>(new Se2Cost(makeSe2Cost(relation)));
}

}  // namespace vgn
