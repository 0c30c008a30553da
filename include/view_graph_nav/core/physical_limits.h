// The physical ranges every input is checked against before it touches state, in the core so that vgn
// and the nodes refuse the same things with the same reason. Each *Problem function returns an empty
// string when the value is acceptable, else one line saying what is wrong (with the value).
//   positions:   finite, |x|, |y| <= kMaxCoordinateM (a robot in a building, a pose-graph data set);
//   angles:      finite, |θ| <= kMaxAngleRad (then wrapped to (-π, π]); larger angles are refused,
//                since wrapping them loses all precision (1e308 rad has no meaningful remainder);
//   covariances: finite, symmetric, eigenvalues in [kMinVariance, kMaxVariance] (m², rad², m⁴ mixed),
//                condition number <= kMaxConditionNumber, so the information C⁻¹ and its square root
//                exist in double precision; node odometry covariances may also be exactly zero (the
//                start of a run) or positive semi-definite.
#pragma once

#include <string>

#include <Eigen/Core>

#include "view_graph_nav/core/geometry.h"

namespace vgn {

constexpr double kMaxCoordinateM = 1e5;
constexpr double kMaxAngleRad = 1e3;
constexpr double kMinVariance = 1e-12;
constexpr double kMaxVariance = 1e6;
constexpr double kMaxConditionNumber = 1e12;

std::string coordinateProblem(double value_m);
std::string angleProblem(double value_rad);
// Position and heading of a pose.
std::string poseProblem(const Pose2& pose);
// A measurement covariance (positive-definite within the ranges above).
std::string covarianceProblem(const Eigen::MatrixXd& covariance);
// A node's odometry covariance: zero or positive semi-definite, eigenvalues <= kMaxVariance.
std::string semiDefiniteCovarianceProblem(const Eigen::MatrixXd& covariance);
// A variance (1×1 covariance).
std::string varianceProblem(double variance);

// Text for a one-line message from untrusted bytes: printable ASCII and well-formed UTF-8 as is, control
// bytes and broken UTF-8 as \xHH (\n, \t, \r as such), at most max_bytes bytes of input (then "...").
std::string escapedForMessage(const std::string& bytes, std::size_t max_bytes = 200);

}  // namespace vgn
