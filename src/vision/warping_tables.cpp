// The immutable set-up of the warping search: hypothesis grids and gather tables, and the prepared
// (blurred, normalised) views. See warping.cpp for the method.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/vision/snapshot_ops.h"
#include "warping_detail.h"

namespace vgn {
namespace warping_detail {
namespace {

#if VGN_WARPING_AVX2
bool cpuHasAvx2Fma() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}
#endif

// Blurred image, affinely mapped to float by (x − offset)·gain.
std::vector<float> toFloat(const Snapshot& b, double offset, double gain) {
  std::vector<float> out(b.values.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<float>((b.values[i] - offset) * gain);
  return out;
}

}  // namespace

WarpCore::WarpCore(int pixels, const WarpingOptions& opts, WarpingKernel kernel, const std::string& who)
    : n(pixels), options(opts) {
  if (pixels < 2) throw InvalidArgument(who + ": pixels must be at least 2, got " + std::to_string(pixels));
  options.validate();
  const long long entries = 1LL * options.alpha_steps * options.rho_steps * pixels;
  if (entries > kMaxTableEntries) {
    throw InvalidArgument(who + ": alpha_steps × rho_steps × pixels = " + std::to_string(entries) +
                          " exceeds the table limit " + std::to_string(kMaxTableEntries));
  }
#if VGN_WARPING_AVX2
  avx2 = kernel == WarpingKernel::kAuto && cpuHasAvx2Fma();
#else
  (void)kernel;
#endif
  for (int a = 0; a < options.alpha_steps; ++a) alpha.push_back(a * kTwoPi / options.alpha_steps);
  for (int k = 0; k < options.psi_steps; ++k) psi.push_back(k * kTwoPi / options.psi_steps);
  for (int r = 0; r < options.rho_steps; ++r) rho.push_back(r * options.rho_max / (options.rho_steps - 1));
  psi_stride = n % options.psi_steps == 0 ? n / options.psi_steps : 0;
  padded = (n + kPadding - 1) / kPadding * kPadding;

  const std::size_t size = static_cast<std::size_t>(entries);
  if (psi_stride > 0) {
    offset.resize(size);
    weight.resize(size);
  } else {
    position.resize(size);
  }
  const double px_per_rad = n / kTwoPi;
  for (int a = 0; a < options.alpha_steps; ++a) {
    for (int r = 0; r < options.rho_steps; ++r) {
      for (int i = 0; i < n; ++i) {
        const std::size_t idx = index(a, r) + static_cast<std::size_t>(i);
        const double delta = displacement(i * kTwoPi / n, alpha[static_cast<std::size_t>(a)],
                                          rho[static_cast<std::size_t>(r)]);
        const double f = snapToWholePixel(i + delta * px_per_rad);
        if (psi_stride > 0) {
          int i0;
          splitPosition(f, n, &i0, &weight[idx]);
          offset[idx] = n - i0;
        } else {
          position[idx] = f;
        }
      }
    }
  }
}
Views prepareViews(const WarpCore& core, const Snapshot& home, const Snapshot& current,
                   CurrentScaling scaling, const std::string& who) {
  requireValidSnapshot(home, (who + ": home").c_str());
  requireValidSnapshot(current, (who + ": current").c_str());
  if (home.size() != current.size()) {
    throw InvalidArgument(who + ": snapshot sizes differ (home " + std::to_string(home.size()) +
                          ", current " + std::to_string(current.size()) + ")");
  }
  if (home.size() != core.n) {
    throw InvalidArgument(who + ": snapshots have " + std::to_string(home.size()) +
                          " pixels, the search was built for " + std::to_string(core.n));
  }
  // Blurred, then mean-free and unit variance (norm √N); normalized() refuses a zero-variance image.
  const double sigma = core.options.blur_sigma_px;
  const Snapshot hb = blurred(home, sigma);
  const Snapshot cb = blurred(current, sigma);
  const double root_n = std::sqrt(static_cast<double>(core.n));
  double mean_h = 0.0, mean_c = 0.0;
  for (int i = 0; i < core.n; ++i) {
    mean_h += hb[i];
    mean_c += cb[i];
  }
  mean_h /= core.n;
  mean_c /= core.n;
  double norm_h = 0.0, norm_c = 0.0;
  for (int i = 0; i < core.n; ++i) {
    norm_h += (hb[i] - mean_h) * (hb[i] - mean_h);
    norm_c += (cb[i] - mean_c) * (cb[i] - mean_c);
  }
  for (const auto& [image, what] : {std::make_pair(&hb, "home"), std::make_pair(&cb, "current")}) {
    try {
      normalized(*image);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(who + ": " + what + ": " + e.what());
    }
  }
  Views v;
  v.s = toFloat(hb, mean_h, root_n / std::sqrt(norm_h));
  v.c = scaling == CurrentScaling::kOwn ? toFloat(cb, mean_c, root_n / std::sqrt(norm_c))
                                        : toFloat(cb, mean_h, root_n / std::sqrt(norm_h));
  if (core.psi_stride > 0) {
    const int n = core.n;
    const std::size_t len = static_cast<std::size_t>(n + core.padded + 1);
    v.rev.resize(len);
    v.slope.resize(len);
    for (std::size_t m = 0; m < len; ++m) {
      const long long mm = static_cast<long long>(m);
      v.rev[m] = v.c[static_cast<std::size_t>(wrapIndex(-mm, n))];
      v.slope[m] = v.c[static_cast<std::size_t>(wrapIndex(1 - mm, n))] - v.rev[m];
    }
  }
  return v;
}

}  // namespace warping_detail
}  // namespace vgn
