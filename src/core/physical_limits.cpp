#include "view_graph_nav/core/physical_limits.h"

#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>

#include "view_graph_nav/core/validation.h"

namespace vgn {

namespace {

constexpr double kSymmetryTolerance = 1e-9;  // relative to the largest |entry|

// Finite, square, symmetric; fills the eigenvalues (ascending) on success.
std::string symmetricProblem(const Eigen::MatrixXd& m, Eigen::VectorXd* eigenvalues) {
  if (m.rows() != m.cols() || m.rows() == 0) return "is not a non-empty square matrix";
  if (!m.allFinite()) return "has a non-finite entry";
  const double scale = m.cwiseAbs().maxCoeff();
  // |c_ij| <= the largest eigenvalue of a positive semi-definite matrix: a larger entry is out of range
  // (and would overflow the eigen-decomposition).
  if (scale > kMaxVariance) return "has an entry " + formatNumber(scale) + " above " + formatNumber(kMaxVariance);
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = r + 1; c < m.cols(); ++c) {
      if (std::abs(m(r, c) - m(c, r)) > kSymmetryTolerance * scale) {
        return "is not symmetric (entry (" + std::to_string(r) + "," + std::to_string(c) + ") = " +
               formatNumber(m(r, c)) + " vs " + formatNumber(m(c, r)) + ")";
      }
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(0.5 * (m + m.transpose()), Eigen::EigenvaluesOnly);
  if (solver.info() != Eigen::Success) return "has no eigen-decomposition";
  *eigenvalues = solver.eigenvalues();
  return "";
}

}  // namespace

std::string coordinateProblem(double value_m) {
  if (!std::isfinite(value_m)) return "coordinate " + formatNumber(value_m) + " is not finite";
  if (std::abs(value_m) > kMaxCoordinateM) {
    return "coordinate " + formatNumber(value_m) + " m is beyond +-" + formatNumber(kMaxCoordinateM) + " m";
  }
  return "";
}

std::string angleProblem(double value_rad) {
  if (!std::isfinite(value_rad)) return "angle " + formatNumber(value_rad) + " is not finite";
  if (std::abs(value_rad) > kMaxAngleRad) {
    return "angle " + formatNumber(value_rad) + " rad is beyond +-" + formatNumber(kMaxAngleRad) + " rad";
  }
  return "";
}

std::string poseProblem(const Pose2& pose) {
  for (double v : {pose.x, pose.y}) {
    const std::string why = coordinateProblem(v);
    if (!why.empty()) return why;
  }
  return angleProblem(pose.theta);
}

std::string covarianceProblem(const Eigen::MatrixXd& covariance) {
  Eigen::VectorXd e;
  const std::string why = symmetricProblem(covariance, &e);
  if (!why.empty()) return why;
  const double lo = e.minCoeff(), hi = e.maxCoeff();
  if (!(lo > 0.0)) return "is not positive-definite (smallest eigenvalue " + formatNumber(lo) + ")";
  if (lo < kMinVariance) {
    return "has an eigenvalue " + formatNumber(lo) + " below " + formatNumber(kMinVariance) +
           " (its information would not be representable)";
  }
  if (hi > kMaxVariance) {
    return "has an eigenvalue " + formatNumber(hi) + " above " + formatNumber(kMaxVariance);
  }
  if (hi / lo > kMaxConditionNumber) {
    return "has condition number " + formatNumber(hi / lo) + " above " + formatNumber(kMaxConditionNumber);
  }
  return "";
}

std::string semiDefiniteCovarianceProblem(const Eigen::MatrixXd& covariance) {
  Eigen::VectorXd e;
  const std::string why = symmetricProblem(covariance, &e);
  if (!why.empty()) return why;
  const double hi = e.maxCoeff();
  if (hi > kMaxVariance) return "has an eigenvalue " + formatNumber(hi) + " above " + formatNumber(kMaxVariance);
  if (e.minCoeff() < -1e-9 * std::max(hi, 1e-300)) {
    return "is not positive semi-definite (eigenvalue " + formatNumber(e.minCoeff()) + ")";
  }
  return "";
}

std::string varianceProblem(double variance) {
  if (!std::isfinite(variance)) return "variance " + formatNumber(variance) + " is not finite";
  if (variance < kMinVariance || variance > kMaxVariance) {
    return "variance " + formatNumber(variance) + " is outside [" + formatNumber(kMinVariance) + ", " +
           formatNumber(kMaxVariance) + "]";
  }
  return "";
}

std::string escapedForMessage(const std::string& bytes, std::size_t max_bytes) {
  std::string out;
  const std::size_t n = std::min(bytes.size(), max_bytes);
  auto hex = [&](unsigned char c) {
    char buffer[8];
    std::snprintf(buffer, sizeof(buffer), "\\x%02x", c);
    out += buffer;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(bytes[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else if (c >= 0xc2 && c <= 0xf4) {
      // A well-formed UTF-8 sequence (the messages' own "→", "²") stays; a broken one is escaped.
      const std::size_t length = c >= 0xf0 ? 4 : c >= 0xe0 ? 3 : 2;
      bool ok = i + length <= n;
      for (std::size_t k = 1; ok && k < length; ++k) ok = (static_cast<unsigned char>(bytes[i + k]) & 0xc0) == 0x80;
      if (ok) {
        out.append(bytes, i, length);
        i += length - 1;
      } else {
        hex(c);
      }
    } else {
      hex(c);
    }
  }
  if (bytes.size() > max_bytes) out += "...";
  return out;
}

}  // namespace vgn
