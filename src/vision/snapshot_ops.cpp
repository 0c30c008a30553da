// Operations on panoramic snapshots (paper §2: eqs 4, 7, 15; notes §1). Snapshots are circular, pixel n
// at bearing n·2π/N counter-clockwise from forward (REP-103).
#include "view_graph_nav/vision/snapshot_ops.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/geometry.h"

namespace vgn {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

int wrapIndex(int i, int n) {
  const int r = i % n;
  return r < 0 ? r + n : r;
}

void requireSameSize(const Snapshot& a, const Snapshot& b, const char* what) {
  if (a.size() != b.size()) {
    throw InvalidArgument(std::string(what) + ": snapshot sizes differ (" + std::to_string(a.size()) +
                          " vs " + std::to_string(b.size()) + ")");
  }
}

// Circular linear interpolation of s at the fractional pixel x.
double interpolate(const Snapshot& s, double x) {
  const int n = s.size();
  const double fl = std::floor(x);
  const double w = x - fl;
  const int i0 = wrapIndex(static_cast<int>(std::fmod(fl, static_cast<double>(n))), n);
  const int i1 = i0 + 1 == n ? 0 : i0 + 1;
  return s[i0] + w * (s[i1] - s[i0]);
}

// c_k = Σ_n a[n]·b[n + k] for k in [0, N).
std::vector<double> circularCorrelation(const Snapshot& a, const Snapshot& b) {
  const int n = a.size();
  std::vector<double> c(static_cast<std::size_t>(n), 0.0);
  for (int k = 0; k < n; ++k) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += a[i] * b[wrapIndex(i + k, n)];
    c[static_cast<std::size_t>(k)] = sum;
  }
  return c;
}

}  // namespace

void requireValidSnapshot(const Snapshot& s, const char* what) {
  if (s.values.empty()) throw InvalidArgument(std::string(what) + ": snapshot is empty");
  for (int i = 0; i < s.size(); ++i) {
    if (!std::isfinite(s[i])) {
      throw InvalidArgument(std::string(what) + ": pixel " + std::to_string(i) + " is not finite (" +
                            num(s[i]) + ")");
    }
  }
}

Snapshot normalized(const Snapshot& s) {
  requireValidSnapshot(s, "normalized");
  const int n = s.size();
  double mean = 0.0;
  double scale = 1.0;
  for (double v : s.values) {
    mean += v;
    scale = std::max(scale, std::fabs(v));
  }
  mean /= n;
  Snapshot out;
  out.values.resize(s.values.size());
  double norm2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double v = s[i] - mean;
    out.values[static_cast<std::size_t>(i)] = v;
    norm2 += v * v;
  }
  const double norm = std::sqrt(norm2);
  // Relative to the grey-level scale, so that rounding residue of a constant image is refused too.
  if (!(norm > 1e-9 * scale * std::sqrt(static_cast<double>(n)))) {
    throw InvalidArgument("normalized: zero-variance snapshot (" + std::to_string(n) + " pixels, all " +
                          num(s[0]) + ")");
  }
  for (double& v : out.values) v /= norm;
  return out;
}

Snapshot blurred(const Snapshot& s, double sigma_px) {
  requireValidSnapshot(s, "blurred");
  if (std::isnan(sigma_px) || std::isinf(sigma_px)) {
    throw InvalidArgument("blurred: sigma_px must be finite, got " + num(sigma_px));
  }
  if (sigma_px <= 0.0) return s;
  const int n = s.size();
  const int radius = static_cast<int>(std::ceil(4.0 * sigma_px));
  std::vector<double> kernel(static_cast<std::size_t>(2 * radius + 1));
  double total = 0.0;
  for (int k = -radius; k <= radius; ++k) {
    const double w = std::exp(-0.5 * (k * k) / (sigma_px * sigma_px));
    kernel[static_cast<std::size_t>(k + radius)] = w;
    total += w;
  }
  Snapshot out;
  out.values.assign(s.values.size(), 0.0);
  for (int i = 0; i < n; ++i) {
    double sum = 0.0;
    for (int k = -radius; k <= radius; ++k) {
      sum += kernel[static_cast<std::size_t>(k + radius)] * s[wrapIndex(i + k, n)];
    }
    out.values[static_cast<std::size_t>(i)] = sum / total;
  }
  return out;
}

Snapshot rotated(const Snapshot& s, double angle_rad) {
  requireValidSnapshot(s, "rotated");
  if (!std::isfinite(angle_rad)) {
    throw InvalidArgument("rotated: angle_rad must be finite, got " + num(angle_rad));
  }
  const int n = s.size();
  // rotated(s, a)(θ) = s(θ + a): pixel i reads s at the fractional pixel i + a·N/2π.
  double shift = std::fmod(angle_rad / kTwoPi, 1.0) * n;
  const double nearest = std::round(shift);
  if (std::fabs(shift - nearest) < 1e-9) shift = nearest;  // whole pixels: an exact circular shift
  Snapshot out;
  out.values.resize(s.values.size());
  for (int i = 0; i < n; ++i) out.values[static_cast<std::size_t>(i)] = interpolate(s, i + shift);
  return out;
}

double dCorr(const Snapshot& a, const Snapshot& b) {
  // Eq. 4: max over rotations φ_s of I_1 ∘ I_2(φ_s), on normalised images.
  requireValidSnapshot(a, "dCorr");
  requireValidSnapshot(b, "dCorr");
  requireSameSize(a, b, "dCorr");
  const std::vector<double> c = circularCorrelation(normalized(a), normalized(b));
  const double best = *std::max_element(c.begin(), c.end());
  return std::clamp(best, -1.0, 1.0);
}

double headingOffset(const Snapshot& current, const Snapshot& home) {
  // Eq. 15: υ = φ_t − φ_r = argmax_φs (I_t ∘ I^h(φ_s)), with I^h(φ_s) = rotated(home, φ_s).
  requireValidSnapshot(current, "headingOffset");
  requireValidSnapshot(home, "headingOffset");
  requireSameSize(current, home, "headingOffset");
  const int n = current.size();
  const std::vector<double> c = circularCorrelation(normalized(current), normalized(home));
  const int k = static_cast<int>(std::max_element(c.begin(), c.end()) - c.begin());
  double offset = 0.0;
  if (n >= 3) {
    const double cm = c[static_cast<std::size_t>(wrapIndex(k - 1, n))];
    const double c0 = c[static_cast<std::size_t>(k)];
    const double cp = c[static_cast<std::size_t>(wrapIndex(k + 1, n))];
    const double curvature = cm - 2.0 * c0 + cp;  // ≤ 0 at a maximum
    if (curvature < 0.0) offset = std::clamp(0.5 * (cm - cp) / curvature, -0.5, 0.5);
  }
  return wrapAngle((k + offset) * kTwoPi / n);
}

double localImageVariation(const Snapshot& x_plus, const Snapshot& x_minus, const Snapshot& y_plus,
                           const Snapshot& y_minus, double h_m) {
  // Eq. 7: liv² = det Σ_φ g gᵀ, g = (∂I/∂x, ∂I/∂y) by central differences.
  requireValidSnapshot(x_plus, "localImageVariation: x_plus");
  requireValidSnapshot(x_minus, "localImageVariation: x_minus");
  requireValidSnapshot(y_plus, "localImageVariation: y_plus");
  requireValidSnapshot(y_minus, "localImageVariation: y_minus");
  requireSameSize(x_plus, x_minus, "localImageVariation: x_plus/x_minus");
  requireSameSize(x_plus, y_plus, "localImageVariation: x_plus/y_plus");
  requireSameSize(x_plus, y_minus, "localImageVariation: x_plus/y_minus");
  if (!(h_m > 0.0) || !std::isfinite(h_m)) {
    throw InvalidArgument("localImageVariation: h_m must be positive and finite, got " + num(h_m));
  }
  const int n = x_plus.size();
  std::vector<double> gx(static_cast<std::size_t>(n));
  std::vector<double> gy(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    gx[static_cast<std::size_t>(i)] = (x_plus[i] - x_minus[i]) / (2.0 * h_m);
    gy[static_cast<std::size_t>(i)] = (y_plus[i] - y_minus[i]) / (2.0 * h_m);
  }
  // det Σ g gᵀ = (Σgx²)(Σgy²) − (Σgx·gy)² = Σ_{i<j} (gx_i·gy_j − gx_j·gy_i)² (Lagrange's identity): a sum
  // of squares, so it cannot cancel to a spurious value or go negative when the gradients are parallel.
  double det = 0.0;
  for (std::size_t i = 0; i < gx.size(); ++i) {
    for (std::size_t j = i + 1; j < gx.size(); ++j) {
      const double cross = gx[i] * gy[j] - gx[j] * gy[i];
      det += cross * cross;
    }
  }
  return std::sqrt(det);
}

}  // namespace vgn
