// Triplet observables and variances (eqs 11–14, notes §3), the residual functors of eqs 9, 10 and 18,
// and the objectives Q_p, Q_r and χ².
#include <cmath>
#include <memory>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <ceres/cost_function.h>
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/random.h"
#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/embedding_costs.h"

namespace vgn {
namespace {

// A covariance of (x_j, y_j, x_k, y_k) with correlated x/y and k inheriting j's error:
// x_k = x_j + (independent second-leg error), so C_jk = C_jj.
Eigen::Matrix4d inheritedCovariance(double scale) {
  Eigen::Matrix2d cjj;
  cjj << 4.0, 3.0, 3.0, 5.0;
  Eigen::Matrix2d c2;
  c2 << 2.0, -0.5, -0.5, 1.0;
  Eigen::Matrix4d c;
  c << cjj, cjj, cjj, cjj + c2;
  return scale * scale * c;
}

// Correlated x/y within j and within k, no cross-covariance (the setting of eqs 12 and 14).
Eigen::Matrix4d blockDiagonalCovariance(double scale) {
  Eigen::Matrix4d c = Eigen::Matrix4d::Zero();
  c.topLeftCorner<2, 2>() << 4.0, 3.5, 3.5, 5.0;
  c.bottomRightCorner<2, 2>() << 2.0, -1.2, -1.2, 1.0;
  return scale * scale * c;
}

TripletMeasurement measurement(const Eigen::Vector2d& xj, const Eigen::Vector2d& xk,
                               const Eigen::Matrix4d& c) {
  TripletMeasurement m;
  m.i = 0;
  m.j = 1;
  m.k = 2;
  m.x_j = xj;
  m.x_k = xk;
  m.covariance = c;
  return m;
}

// s and d of a sample z = (x_j, y_j, x_k, y_k) with x_i = 0, a = −x_j, b = x_k − x_j.
double dotOf(const Eigen::Vector4d& z) { return -z[0] * (z[2] - z[0]) - z[1] * (z[3] - z[1]); }
double crossOf(const Eigen::Vector4d& z) { return -z[0] * (z[3] - z[1]) + z[1] * (z[2] - z[0]); }

// Sample variances of s and d from `samples` draws of N(μ, C).
void monteCarloVariances(const TripletMeasurement& m, int samples, std::uint64_t seed, double* var_s,
                         double* var_d) {
  const Eigen::Matrix4d l = m.covariance.llt().matrixL();
  const Eigen::Vector4d mu(m.x_j.x(), m.x_j.y(), m.x_k.x(), m.x_k.y());
  Random rng(seed);
  double sum_s = 0.0, sum_s2 = 0.0, sum_d = 0.0, sum_d2 = 0.0;
  for (int n = 0; n < samples; ++n) {
    Eigen::Vector4d z;
    for (int r = 0; r < 4; ++r) z[r] = rng.gaussian(1.0);
    const Eigen::Vector4d x = mu + l * z;
    const double s = dotOf(x), d = crossOf(x);
    sum_s += s;
    sum_s2 += s * s;
    sum_d += d;
    sum_d2 += d * d;
  }
  *var_s = (sum_s2 - sum_s * sum_s / samples) / (samples - 1);
  *var_d = (sum_d2 - sum_d * sum_d / samples) / (samples - 1);
}

// s and d are quadratic forms zᵀAz; for z ~ N(μ, C), Var = 4μᵀACAμ (the first-order term) + 2tr(ACAC).
double secondOrderTerm(const Eigen::Matrix4d& a, const Eigen::Matrix4d& c) {
  return 2.0 * (a * c * a * c).trace();
}
Eigen::Matrix4d dotForm() {
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();  // s = x_j² + y_j² − x_j x_k − y_j y_k
  a(0, 0) = a(1, 1) = 1.0;
  a(0, 2) = a(2, 0) = a(1, 3) = a(3, 1) = -0.5;
  return a;
}
Eigen::Matrix4d crossForm() {
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();  // d = y_j x_k − x_j y_k
  a(1, 2) = a(2, 1) = 0.5;
  a(0, 3) = a(3, 0) = -0.5;
  return a;
}

// Eq. 12 with the typo corrected (σ_{x_j y_j}) and eq. 14, both for C_jk = 0.
double eq12Corrected(const TripletMeasurement& m) {
  const double xj = m.x_j.x(), yj = m.x_j.y(), xk = m.x_k.x(), yk = m.x_k.y();
  const Eigen::Matrix4d& c = m.covariance;
  return std::pow(2 * xj - xk, 2) * c(0, 0) + xj * xj * c(2, 2) + std::pow(2 * yj - yk, 2) * c(1, 1) +
         yj * yj * c(3, 3) + 2 * (2 * xj - xk) * (2 * yj - yk) * c(0, 1) + 2 * xj * yj * c(2, 3);
}
// Eq. 12 as printed: σ_{x_j y_i}, the covariance of x_j with y_i, which is 0 since x_i = 0 is exact.
double eq12Printed(const TripletMeasurement& m) {
  const double xj = m.x_j.x(), yj = m.x_j.y(), xk = m.x_k.x(), yk = m.x_k.y();
  const Eigen::Matrix4d& c = m.covariance;
  const double sigma_xj_yi = 0.0;
  return std::pow(2 * xj - xk, 2) * c(0, 0) + xj * xj * c(2, 2) + std::pow(2 * yj - yk, 2) * c(1, 1) +
         yj * yj * c(3, 3) + 2 * (2 * xj - xk) * (2 * yj - yk) * sigma_xj_yi + 2 * xj * yj * c(2, 3);
}
double eq14(const TripletMeasurement& m) {
  const double xj = m.x_j.x(), yj = m.x_j.y(), xk = m.x_k.x(), yk = m.x_k.y();
  const Eigen::Matrix4d& c = m.covariance;
  return yk * yk * c(0, 0) + xk * xk * c(1, 1) + yj * yj * c(2, 2) + xj * xj * c(3, 3) -
         2 * xk * yk * c(0, 1) - 2 * xj * yj * c(2, 3);
}

// Monte-Carlo bound: with N draws the sample variance of a (near-)Gaussian quantity has relative
// standard error √(2/(N−1)); 5 standard errors, plus the second-order term the first-order variance
// omits (computed exactly above and ≤ 1e-3 relative at this noise level).
constexpr int kSamples = 400000;
const double kMonteCarloRelTol = 5.0 * std::sqrt(2.0 / (kSamples - 1));  // ≈ 1.1 %

TEST(TripletObservables, DotAndCrossUseAEqualsMinusXj) {
  // Noise-free triangle: node i at the origin of its own frame, j and k measured in it.
  const Eigen::Vector2d xj(2.0, 0.5), xk(2.5, 2.0);
  const TripletObservables o = tripletObservables(measurement(xj, xk, blockDiagonalCovariance(0.01)));
  const Eigen::Vector2d a = -xj, b = xk - xj;
  EXPECT_DOUBLE_EQ(o.dot, a.dot(b));
  EXPECT_DOUBLE_EQ(o.cross, a.x() * b.y() - a.y() * b.x());
  // Eq. 11/13 in terms of lengths and the inner angle α_ijk at j.
  const double alpha = std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x());
  EXPECT_NEAR(o.dot, a.norm() * b.norm() * std::cos(alpha), 1e-12);
  EXPECT_NEAR(o.cross, a.norm() * b.norm() * std::sin(alpha), 1e-12);
}

TEST(TripletObservables, SignFixMakesTheResidualVanishAtTheTruthAndThePrintedSignDoesNot) {
  // Global truth: x_i, x_j, x_k anywhere; the measurement is x_j, x_k in i's frame (rotated, translated).
  const Pose2 pi{1.0, -2.0, 0.7};
  const Eigen::Vector2d gi = pi.position(), gj(3.0, -1.0), gk(2.0, 1.5);
  const Eigen::Matrix2d rt = rotation(pi.theta).transpose();
  const TripletMeasurement m = measurement(rt * (gj - gi), rt * (gk - gi), blockDiagonalCovariance(0.01));
  const TripletCost cost = makeTripletCost(m);
  double r[2];
  cost(gi.data(), gj.data(), gk.data(), r);
  EXPECT_NEAR(r[0], 0.0, 1e-9);
  EXPECT_NEAR(r[1], 0.0, 1e-9);
  // The printed observation s(Δx_ij, Δx_jk) = x_j·(x_k − x_j) is the negative: with it the truth is not
  // a zero of eq. 10.
  const double printed_dot = m.x_j.dot(m.x_k - m.x_j);
  const double printed_cross = m.x_j.x() * (m.x_k - m.x_j).y() - m.x_j.y() * (m.x_k - m.x_j).x();
  EXPECT_NEAR(printed_dot, -tripletObservables(m).dot, 1e-12);
  EXPECT_NEAR(printed_cross, -tripletObservables(m).cross, 1e-12);
  TripletCost printed = cost;
  printed.dot = printed_dot;
  printed.cross = printed_cross;
  printed(gi.data(), gj.data(), gk.data(), r);
  EXPECT_GT(std::abs(r[0]), 1.0);
  EXPECT_GT(std::abs(r[1]), 1.0);
}

TEST(TripletObservables, WithoutCrossCovarianceTheVariancesAreEqs12And14) {
  const TripletMeasurement m = measurement({1.2, 0.4}, {1.0, 1.6}, blockDiagonalCovariance(0.05));
  const TripletObservables o = tripletObservables(m);
  EXPECT_NEAR(o.dot_variance, eq12Corrected(m), 1e-15);
  EXPECT_NEAR(o.cross_variance, eq14(m), 1e-15);
}

TEST(TripletObservables, FirstOrderVariancesMatchMonteCarloWithCrossCovariance) {
  const TripletMeasurement m = measurement({1.2, 0.4}, {1.0, 1.6}, inheritedCovariance(0.01));
  const TripletObservables o = tripletObservables(m);
  // The neglected second-order term is tiny here, which is what makes the first-order variance usable.
  EXPECT_LT(secondOrderTerm(dotForm(), m.covariance) / o.dot_variance, 1e-3);
  EXPECT_LT(secondOrderTerm(crossForm(), m.covariance) / o.cross_variance, 1e-3);
  double var_s = 0.0, var_d = 0.0;
  monteCarloVariances(m, kSamples, 11, &var_s, &var_d);
  EXPECT_NEAR(var_s / o.dot_variance, 1.0, kMonteCarloRelTol + 1e-3);
  EXPECT_NEAR(var_d / o.cross_variance, 1.0, kMonteCarloRelTol + 1e-3);
}

TEST(TripletObservables, TheCrossCovarianceTermMatters) {
  const TripletMeasurement m = measurement({1.2, 0.4}, {1.0, 1.6}, inheritedCovariance(0.01));
  TripletMeasurement without = m;
  without.covariance.topRightCorner<2, 2>().setZero();
  without.covariance.bottomLeftCorner<2, 2>().setZero();
  const TripletObservables full = tripletObservables(m), neglected = tripletObservables(without);
  double var_s = 0.0, var_d = 0.0;
  monteCarloVariances(m, kSamples, 12, &var_s, &var_d);
  // Dropping C_jk (eqs 12/14) misses the Monte-Carlo variance by far more than the tolerance.
  EXPECT_GT(std::abs(var_s / neglected.dot_variance - 1.0), 10.0 * kMonteCarloRelTol);
  EXPECT_GT(std::abs(var_d / neglected.cross_variance - 1.0), 10.0 * kMonteCarloRelTol);
  EXPECT_NEAR(var_s / full.dot_variance, 1.0, kMonteCarloRelTol + 1e-3);
  EXPECT_NEAR(var_d / full.cross_variance, 1.0, kMonteCarloRelTol + 1e-3);
}

TEST(TripletObservables, Eq12TypoCorrectionAgreesWithMonteCarloAndThePrintedFormDoesNot) {
  // Strong x/y correlation of x_j, so the σ_{x_j y_j} term of eq. 12 carries weight.
  const TripletMeasurement m = measurement({1.2, 0.4}, {1.0, 1.6}, blockDiagonalCovariance(0.01));
  double var_s = 0.0, var_d = 0.0;
  monteCarloVariances(m, kSamples, 13, &var_s, &var_d);
  EXPECT_NEAR(var_s / eq12Corrected(m), 1.0, kMonteCarloRelTol + 1e-3);
  EXPECT_GT(std::abs(var_s / eq12Printed(m) - 1.0), 10.0 * kMonteCarloRelTol);
  EXPECT_NEAR(var_d / eq14(m), 1.0, kMonteCarloRelTol + 1e-3);
}

TEST(TripletObservables, LargeNoiseMonteCarloMatchesTheExactQuadraticFormVariance) {
  // At ~50 % noise the first-order variance is visibly low; the exact Gaussian variance explains the gap,
  // so the Monte-Carlo machinery itself is sound (and can see a few-per-cent error).
  const TripletMeasurement m = measurement({1.2, 0.4}, {1.0, 1.6}, inheritedCovariance(0.25));
  const TripletObservables o = tripletObservables(m);
  const double exact_s = o.dot_variance + secondOrderTerm(dotForm(), m.covariance);
  const double exact_d = o.cross_variance + secondOrderTerm(crossForm(), m.covariance);
  EXPECT_GT(exact_s / o.dot_variance - 1.0, 0.05);
  EmbeddingOptions second_order;
  second_order.second_order_variance = true;
  const TripletObservables o2 = tripletObservables(m, second_order);
  EXPECT_NEAR(o2.dot_variance, exact_s, 1e-12 * exact_s);
  EXPECT_NEAR(o2.cross_variance, exact_d, 1e-12 * exact_d);
  double var_s = 0.0, var_d = 0.0;
  monteCarloVariances(m, kSamples, 14, &var_s, &var_d);
  // Heavier tails than Gaussian at this noise (kurtosis up to ~6: 5 standard errors ≈ 1.8 %): allow 2 %.
  EXPECT_NEAR(var_s / exact_s, 1.0, 0.02);
  EXPECT_NEAR(var_d / exact_d, 1.0, 0.02);
  EXPECT_GT(var_s / o.dot_variance - 1.0, 0.03);
}

TEST(TripletObservables, SecondOrderVarianceStaysPositiveForAShortLeg) {
  // Go and return along a 1 mm edge: the first-order σ²_s ∝ |x_j|² σ² nearly vanishes (weight from the
  // floor), the exact variance keeps the O(σ⁴) term; checked against Monte Carlo.
  TripletMeasurement m = measurement({1e-3, 0.0}, {0.0, 0.0}, inheritedCovariance(0.01));
  m.k = m.i;
  EmbeddingOptions second_order;
  second_order.second_order_variance = true;
  const TripletObservables first = tripletObservables(m), exact = tripletObservables(m, second_order);
  double var_s = 0.0, var_d = 0.0;
  monteCarloVariances(m, kSamples, 15, &var_s, &var_d);
  EXPECT_LT(first.dot_variance, 0.1 * var_s);
  // s is far from Gaussian here (a χ²-like square): 5 standard errors √((κ−1)/N) with κ ≤ 15 ≈ 3 %.
  EXPECT_NEAR(var_s / exact.dot_variance, 1.0, 0.04);
  EXPECT_NEAR(var_d / exact.cross_variance, 1.0, 0.04);
}

TEST(TripletObservables, VariancesAreFlooredWhereTheGradientVanishes) {
  EmbeddingOptions options;
  options.dot_variance_floor = 1e-6;
  options.cross_variance_floor = 2e-6;
  const TripletMeasurement zero =
      measurement(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Matrix4d::Identity());
  const TripletObservables o = tripletObservables(zero, options);
  EXPECT_EQ(o.dot_variance, 1e-6);
  EXPECT_EQ(o.cross_variance, 2e-6);
  const TripletCost c = makeTripletCost(measurement({0, 0}, {0, 0}, Eigen::Matrix4d::Identity()), options);
  EXPECT_DOUBLE_EQ(c.dot_weight, 1e3);
}

TEST(TripletCost, CeresCostFunctionMatchesTheFunctorAndHasThreeBlocks) {
  TripletMeasurement m = measurement({1.2, 0.4}, {1.0, 1.6}, inheritedCovariance(0.02));
  std::unique_ptr<ceres::CostFunction> f(newTripletCostFunction(m, {}));
  ASSERT_EQ(f->parameter_block_sizes().size(), 3u);
  EXPECT_EQ(f->num_residuals(), 2);
  const double xi[2] = {0.1, -0.2}, xj[2] = {1.0, 0.5}, xk[2] = {1.3, 1.4};
  const double* params[3] = {xi, xj, xk};
  double r[2], r_functor[2];
  ASSERT_TRUE(f->Evaluate(params, r, nullptr));
  makeTripletCost(m)(xi, xj, xk, r_functor);
  EXPECT_DOUBLE_EQ(r[0], r_functor[0]);
  EXPECT_DOUBLE_EQ(r[1], r_functor[1]);
}

// The hand-written Jacobians of the position cost functions against the exact derivatives of the same
// functors (Ceres' Jets, as its autodiff computes them), at points away from the measurement (non-zero
// residuals), and with a null block (a constant parameter).
template <int kResiduals, int kBlocks, typename Functor>
void expectJacobiansEqualJets(const ceres::CostFunction& hand, const Functor& functor,
                              const std::vector<Eigen::Vector2d>& points) {
  using Jet = ceres::Jet<double, 2 * kBlocks>;
  ASSERT_EQ(hand.num_residuals(), kResiduals);
  ASSERT_EQ(hand.parameter_block_sizes(), std::vector<int32_t>(kBlocks, 2));
  ASSERT_EQ(points.size(), static_cast<std::size_t>(kBlocks));
  Jet x[kBlocks][2], r[kResiduals];
  for (int b = 0; b < kBlocks; ++b) {
    for (int c = 0; c < 2; ++c) x[b][c] = Jet(points[static_cast<std::size_t>(b)][c], 2 * b + c);
  }
  if constexpr (kBlocks == 3) {
    functor(x[0], x[1], x[2], r);
  } else {
    functor(x[0], x[1], r);
  }
  const double* params[kBlocks];
  double jac[kBlocks][2 * kResiduals], residual[kResiduals];
  double* jacobians[kBlocks];
  for (int b = 0; b < kBlocks; ++b) {
    params[b] = points[static_cast<std::size_t>(b)].data();
    jacobians[b] = jac[b];
  }
  ASSERT_TRUE(hand.Evaluate(params, residual, jacobians));
  for (int row = 0; row < kResiduals; ++row) {
    EXPECT_DOUBLE_EQ(residual[row], r[row].a);
    for (int b = 0; b < kBlocks; ++b) {
      for (int c = 0; c < 2; ++c) {
        const double exact = r[row].v[2 * b + c];
        EXPECT_NEAR(jac[b][2 * row + c], exact, 1e-12 * (1.0 + std::abs(exact))) << "row " << row << " block " << b;
      }
    }
  }
  // A null block is skipped and the others are written as before; residuals alone need no Jacobians.
  const std::vector<double> first(jac[0], jac[0] + 2 * kResiduals);
  jacobians[1] = nullptr;
  ASSERT_TRUE(hand.Evaluate(params, residual, jacobians));
  EXPECT_EQ(std::vector<double>(jac[0], jac[0] + 2 * kResiduals), first);
  ASSERT_TRUE(hand.Evaluate(params, residual, nullptr));
  EXPECT_DOUBLE_EQ(residual[0], r[0].a);
}

TEST(PositionCostFunctions, HandWrittenJacobiansEqualTheExactDerivatives) {
  const EmbeddingOptions options;
  const TripletMeasurement m = measurement({1.2, 0.4}, {1.0, 1.6}, inheritedCovariance(0.02));
  std::unique_ptr<ceres::CostFunction> triplet(newTripletCostFunction(m, options));
  expectJacobiansEqualJets<2, 3>(*triplet, makeTripletCost(m, options), {{0.1, -0.2}, {1.0, 0.5}, {1.3, 1.4}});
  expectJacobiansEqualJets<2, 3>(*triplet, makeTripletCost(m, options), {{-2.0, 0.7}, {0.3, -1.1}, {0.35, -1.05}});

  TripletMeasurement back = measurement({1.5, -0.3}, {0.01, -0.02}, inheritedCovariance(0.02));
  back.k = back.i;
  std::unique_ptr<ceres::CostFunction> go_and_return(newTripletCostFunction(back, options));
  expectJacobiansEqualJets<2, 2>(*go_and_return, makeGoAndReturnCost(back, options), {{0.2, 0.1}, {1.6, -0.1}});

  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * 1e-4;
  cov(0, 1) = cov(1, 0) = 3e-5;
  const PoseRelation leg{0, 1, Pose2{0.8, -0.3, 0.4}, cov};
  std::unique_ptr<ceres::CostFunction> length(newLegLengthCostFunction(leg, options));
  expectJacobiansEqualJets<1, 2>(*length, makeLegLengthCost(leg, options), {{0.2, 0.1}, {1.1, -0.3}});
  expectJacobiansEqualJets<1, 2>(*length, makeLegLengthCost(leg, options), {{-0.4, 2.0}, {-0.41, 2.02}});
}

TEST(GoAndReturnCost, PassesNodeIOnceAndEqualsTheTripletWithIRepeated) {
  // {i, j, i}: x_k ≈ 0 in i's frame.
  TripletMeasurement m = measurement({1.5, -0.3}, {0.01, -0.02}, inheritedCovariance(0.02));
  m.k = m.i;
  std::unique_ptr<ceres::CostFunction> f(newTripletCostFunction(m, {}));
  ASSERT_EQ(f->parameter_block_sizes().size(), 2u);
  const double xi[2] = {0.2, 0.1}, xj[2] = {1.6, -0.1};
  const double* params[2] = {xi, xj};
  double r[2], jac_i[4], jac_j[4];
  double* jacobians[2] = {jac_i, jac_j};
  ASSERT_TRUE(f->Evaluate(params, r, jacobians));
  // The same residual from the general triplet functor with i's position passed as both i and k.
  const TripletCost general = makeTripletCost(m);
  double r_general[2];
  general(xi, xj, xi, r_general);
  EXPECT_NEAR(r[0], r_general[0], 1e-12);
  EXPECT_NEAR(r[1], r_general[1], 1e-12);
  // The Jacobian w.r.t. x_i is the sum of the general functor's i and k derivatives (central differences).
  const double h = 1e-6;
  for (int c = 0; c < 2; ++c) {
    double plus[2] = {xi[0], xi[1]}, minus[2] = {xi[0], xi[1]};
    plus[c] += h;
    minus[c] -= h;
    double rp[2], rm[2];
    general(plus, xj, plus, rp);
    general(minus, xj, minus, rm);
    for (int row = 0; row < 2; ++row) {
      const double analytic = jac_i[row * 2 + c];
      EXPECT_NEAR(analytic, (rp[row] - rm[row]) / (2 * h), 1e-5 * (1.0 + std::abs(analytic)));
    }
  }
  // Eq. 10 for {i, j, i}: the cross product of a with itself is 0, so its residual is constant.
  EXPECT_EQ(jac_i[2], 0.0);
  EXPECT_EQ(jac_i[3], 0.0);
  EXPECT_NEAR(r[1], -makeGoAndReturnCost(m).cross_weight * tripletObservables(m).cross, 1e-12);
  // ∂s/∂x_i = 2(x_i − x_j), weighted.
  const double w = makeGoAndReturnCost(m).dot_weight;
  EXPECT_NEAR(jac_i[0], w * 2 * (xi[0] - xj[0]), 1e-9 * w);
  EXPECT_NEAR(jac_j[1], -w * 2 * (xi[1] - xj[1]), 1e-9 * w);
}

TEST(HeadingCost, SquareIsTwoMinusTwoCosineAndPeriodic) {
  HeadingMeasurement m;
  m.from = 0;
  m.to = 1;
  m.delta_rad = 0.4;
  m.variance_rad2 = 0.01;
  const HeadingCost c = makeHeadingCost(m);
  EXPECT_DOUBLE_EQ(c.weight, 10.0);
  for (double r = -3.0 * kPi; r <= 3.0 * kPi; r += 0.37) {
    const double phi_i = 0.3, phi_j = phi_i + m.delta_rad + r;
    double res = 0.0;
    c(&phi_i, &phi_j, &res);
    // ‖x_ij − Δx_ij‖² of eq. 18 with the unit vectors of φ_j − φ_i and Δω, weighted by 1/σ².
    const Eigen::Vector2d x(std::sin(phi_j - phi_i), std::cos(phi_j - phi_i));
    const Eigen::Vector2d dx(std::sin(m.delta_rad), std::cos(m.delta_rad));
    EXPECT_NEAR(res * res, 100.0 * (x - dx).squaredNorm(), 1e-9);
    EXPECT_NEAR(res * res, 100.0 * (2.0 - 2.0 * std::cos(r)), 1e-9);
    const double phi_j_turned = phi_j + kTwoPi;
    double res2 = 0.0;
    c(&phi_i, &phi_j_turned, &res2);
    EXPECT_NEAR(res2 * res2, res * res, 1e-9);
  }
  // Small residuals: ≈ w·r, the unwrapped eq. 17.
  const double phi_i = 0.0, phi_j = 0.4 + 1e-3;
  double res = 0.0;
  c(&phi_i, &phi_j, &res);
  EXPECT_NEAR(res, 10.0 * 1e-3, 1e-9);
}

TEST(HeadingCost, VarianceFloor) {
  HeadingMeasurement m;
  m.variance_rad2 = 1e-20;
  EmbeddingOptions options;
  options.heading_variance_floor = 1e-8;
  EXPECT_DOUBLE_EQ(makeHeadingCost(m, options).weight, 1e4);
}

TEST(Se2Cost, WeightedSquareIsChi2WithAnisotropicInformation) {
  // Two nodes; a rotated relation and an anisotropic, correlated covariance.
  PoseRelation rel;
  rel.from = 0;
  rel.to = 1;
  rel.delta = {1.0, 0.2, 0.9};
  rel.covariance << 0.04, 0.015, 0.002, 0.015, 0.01, -0.001, 0.002, -0.001, 0.003;
  const Pose2 xi{0.3, -0.1, 0.2}, xj{1.1, 0.6, 1.3};
  // g2o's error by hand: e_t = R(dθ)ᵀ(R_iᵀ(p_j − p_i) − t_ij), e_θ = wrap(θ_j − θ_i − dθ).
  const Eigen::Vector2d t_local = rotation(xi.theta).transpose() * (xj.position() - xi.position());
  const Eigen::Vector2d e_t = rotation(rel.delta.theta).transpose() * (t_local - rel.delta.position());
  const Eigen::Vector3d e(e_t.x(), e_t.y(), wrapAngle(xj.theta - xi.theta - rel.delta.theta));
  const Eigen::Matrix3d omega = rel.covariance.inverse();
  const double chi2 = e.dot(omega * e);
  EXPECT_TRUE(se2Error(xi, xj, rel.delta).isApprox(e, 1e-12));

  std::unique_ptr<ceres::CostFunction> f(newSe2CostFunction(rel));
  const double pi[3] = {xi.x, xi.y, xi.theta}, pj[3] = {xj.x, xj.y, xj.theta};
  const double* params[2] = {pi, pj};
  double r[3];
  ASSERT_TRUE(f->Evaluate(params, r, nullptr));
  EXPECT_NEAR(r[0] * r[0] + r[1] * r[1] + r[2] * r[2], chi2, 1e-10 * chi2);
  // The pose_graph_2d example's L·e gives a different value for this Ω.
  const Eigen::Matrix3d l = omega.llt().matrixL();
  EXPECT_GT(std::abs((l * e).squaredNorm() - chi2), 0.1 * chi2);
  // And the frame-i error (TORO's convention) differs from g2o's here, so the test tells them apart.
  const Eigen::Vector3d e_frame_i(t_local.x() - rel.delta.x, t_local.y() - rel.delta.y, e.z());
  EXPECT_GT(std::abs(e_frame_i.dot(omega * e_frame_i) - chi2), 0.01 * chi2);

  ViewGraph g;
  g.addNode(Snapshot{}, xi);
  g.addNode(Snapshot{}, xj);
  g.addPoseRelation(rel);
  EXPECT_NEAR(se2Chi2(g), chi2, 1e-10 * chi2);
}

TEST(Se2Cost, UpperSqrtInformation) {
  Eigen::Matrix3d omega;
  omega << 50.0, 10.0, -3.0, 10.0, 20.0, 2.0, -3.0, 2.0, 400.0;
  const Eigen::Matrix3d u = upperSqrtInformation(omega);
  EXPECT_TRUE((u.transpose() * u).isApprox(omega, 1e-12));
  EXPECT_EQ(u(1, 0), 0.0);
  EXPECT_EQ(u(2, 0), 0.0);
  EXPECT_EQ(u(2, 1), 0.0);
  EXPECT_THROW(upperSqrtInformation(-omega), InvalidArgument);
  PoseRelation bad;
  bad.covariance = -Eigen::Matrix3d::Identity();
  EXPECT_THROW(makeSe2Cost(bad), InvalidArgument);
}

TEST(Se2Cost, AngleResidualIsWrapped) {
  PoseRelation rel;
  rel.delta = {1.0, 0.0, 3.1};
  const Se2Cost c = makeSe2Cost(rel);
  const double pi[3] = {0.0, 0.0, 0.0}, pj[3] = {1.0, 0.0, -3.1};  // θ_j − θ_i − dθ = −6.2 ≡ 0.083
  double r[3];
  c(pi, pj, r);
  EXPECT_NEAR(r[2], wrapAngle(-6.2), 1e-12);
}

TEST(Objectives, ZeroAtTheTruthAndSumOfWeightedSquares) {
  // Three nodes, consistent measurements: Q_p = Q_r = χ² = 0; moving one node raises them by the
  // functors' squared residuals.
  const std::vector<Pose2> truth = {{0.0, 0.0, 0.0}, {1.0, 0.0, 0.5}, {1.5, 1.0, -2.0}};
  ViewGraph g;
  for (const Pose2& p : truth) g.addNode(Snapshot{}, p);
  TripletMeasurement t;
  t.i = 0;
  t.j = 1;
  t.k = 2;
  t.x_j = between(truth[0], truth[1]).position();
  t.x_k = between(truth[0], truth[2]).position();
  t.covariance = inheritedCovariance(0.01);
  g.addTriplet(t);
  TripletMeasurement back = t;
  back.k = 0;
  back.x_k = Eigen::Vector2d::Zero();
  g.addTriplet(back);
  HeadingMeasurement h;
  h.from = 1;
  h.to = 2;
  h.delta_rad = truth[2].theta - truth[1].theta;
  h.variance_rad2 = 0.004;
  g.addHeading(h);
  PoseRelation r;
  r.from = 1;
  r.to = 2;
  r.delta = between(truth[1], truth[2]);
  r.covariance = Eigen::Vector3d(0.01, 0.02, 0.003).asDiagonal();
  g.addPoseRelation(r);
  EXPECT_NEAR(positionObjective(g), 0.0, 1e-18);
  EXPECT_NEAR(headingObjective(g), 0.0, 1e-18);
  EXPECT_NEAR(se2Chi2(g), 0.0, 1e-18);

  g.setPose(2, {1.6, 0.9, -1.8});
  const double x0[2] = {0.0, 0.0}, x1[2] = {1.0, 0.0}, x2[2] = {1.6, 0.9};
  double rt[2], rb[2];
  makeTripletCost(t)(x0, x1, x2, rt);
  makeGoAndReturnCost(back)(x0, x1, rb);
  EXPECT_NEAR(positionObjective(g), rt[0] * rt[0] + rt[1] * rt[1] + rb[0] * rb[0] + rb[1] * rb[1], 1e-9);
  EXPECT_NEAR(headingObjective(g), (2.0 - 2.0 * std::cos(-1.8 - 0.5 - h.delta_rad)) / 0.004, 1e-9);
}

}  // namespace
}  // namespace vgn
