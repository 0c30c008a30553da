// Scene-based homing by image warping (Franz et al. 1998; paper eq. 1; notes §1) and min-warping
// (Möller 2009) on circular 1-D snapshots, pixel n at bearing θ_n = n·2π/N counter-clockwise (REP-103).
//
// Images: blurred, mean-subtracted and scaled to unit variance (float). A hypothesis (α, ψ, ρ) predicts
// the snapshot from the current view C as Ŝ(θ_n) = C(φ(θ_n)),
// φ(θ) = θ + atan2(ρ sin(θ−α), 1 − ρ cos(θ−α)) − ψ, read with circular linear interpolation at the
// fractional pixel φ·N/2π.
//
// Warping objective. The warp resamples C non-uniformly (it magnifies the side towards α and compresses
// the opposite side), so Ŝ does not have the mean and variance of S even at the true hypothesis; with
// C normalised once, the SSD minimum is biased (by a grid step in α and ρ on the equal-distance test
// scene). So the prediction is normalised per candidate: with p_n = Ŝ(θ_n) and s_n the normalised
// snapshot (Σs = 0, Σs² = N),
//   SSD(s, normalised p) = 2N(1 − NCC),  NCC = Σ s p / sqrt(N Σp² − (Σp)²).
// The search maximises the key NCC·|NCC| = (Σsp)·|Σsp| / (N Σp² − (Σp)²) (no square root per candidate;
// 0 for a flat prediction, N Σp² − (Σp)² ≤ 1e-6 N²). Min-warping compares columns one by one and uses
// the SSD of the once-normalised images (notes §1).
//
// Fast path (psi_steps divides N, so ψ_k is a shift by a whole number of pixels). For each (α, ρ) the
// table holds, per pixel n, the integer part i_n and weight w_n of f_n = n + atan2(…)·N/2π. For a shift
// by k pixels
//   Ŝ_k(n) = C[i_n − k] + w_n·(C[i_n − k + 1] − C[i_n − k]).
// With the reversed view R[m] = C[(−m) mod N] and its slope D[m] = R[m − 1] − R[m], both stored for
// m in [0, N + P] (P = the shift count padded to a multiple of 24), this is
//   Ŝ_k(n) = R[o_n + k] + w_n·D[o_n + k],  o_n = N − i_n in [1, N],
// so for a fixed n consecutive shifts k read consecutive memory. A kernel call holds the sums of a block
// of shifts (12 with the portable 4-wide kernel, 24 with AVX2) in SIMD registers, runs over n
// (branch-free), and writes one key per shift. Min-warping runs the ρ loop inside, keeping a running
// minimum per shift. The AVX2 kernels use fused multiply-adds; the portable ones do not.
//
// Exact agreement: fractional positions within 1e-9 px of a whole pixel are taken as that pixel in every
// path, and the scalar code (straightforward search, fractional-ψ path, re-evaluation of the winner)
// does the same float operations in the same order as the kernel the instance dispatches to (fused or
// not, sums over n = 0…N−1), so all paths of one instance give the same estimate bit for bit.
//
// This file: the API and the scalar searches; warping_tables.cpp builds the grids and gather tables,
// warping_kernels_portable.cpp and warping_kernels_avx2.cpp hold the fast-path kernels.
#include "view_graph_nav/vision/warping.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/core/yaml_params.h"
#include "warping_detail.h"

namespace vgn {

using namespace warping_detail;

namespace {

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// ----- Scalar searches (straightforward, fractional ψ) and evaluation of single candidates -----------

// Sums of candidate (a, r, k), pixel i read at position(a, r, k, i).
template <bool kFused, typename Position>
Sums warpSums(const WarpCore& core, const Views& v, int a, int r, int k, const Position& position) {
  Sums z;
  for (int i = 0; i < core.n; ++i) {
    const float p = predict<kFused>(v.c.data(), core.n, position(a, r, k, i));
    accumulate<kFused>(&z, v.s[static_cast<std::size_t>(i)], p);
  }
  return z;
}

template <bool kFused, typename Position>
Best warpingSearchT(const WarpCore& core, const Views& v, bool skip_identity_repeats,
                    const Position& position) {
  Best best;
  for (int a = 0; a < core.options.alpha_steps; ++a) {
    for (int r = 0; r < core.options.rho_steps; ++r) {
      if (skip_identity_repeats && r == 0 && a > 0) continue;  // see warpingScanPortable
      for (int k = 0; k < core.options.psi_steps; ++k) {
        best.offer(-nccKey<kFused>(warpSums<kFused>(core, v, a, r, k, position), core.n), a, r, k);
      }
    }
  }
  return best;
}

template <typename Position>
Best warpingSearch(const WarpCore& core, const Views& v, bool skip_identity_repeats,
                   const Position& position) {
  return core.avx2 ? warpingSearchT<true>(core, v, skip_identity_repeats, position)
                   : warpingSearchT<false>(core, v, skip_identity_repeats, position);
}

// SSD 2N(1 − NCC) of the normalised prediction of candidate (a, r, k).
template <typename Position>
double warpingSsd(const WarpCore& core, const Views& v, int a, int r, int k, const Position& position) {
  const double c = core.avx2 ? ncc<true>(warpSums<true>(core, v, a, r, k, position), core.n)
                             : ncc<false>(warpSums<false>(core, v, a, r, k, position), core.n);
  return 2.0 * core.n * (1.0 - c);
}

// The ρ index maximising the warping key at (α_a, ψ_k) (first strict maximum).
template <typename Position>
int refitRho(const WarpCore& core, const Views& v, int a, int k, const Position& position) {
  Best best;
  for (int r = 0; r < core.options.rho_steps; ++r) {
    const float key = core.avx2 ? nccKey<true>(warpSums<true>(core, v, a, r, k, position), core.n)
                                : nccKey<false>(warpSums<false>(core, v, a, r, k, position), core.n);
    best.offer(-key, a, r, k);
  }
  return best.r;
}

template <bool kFused, typename Position>
Best minWarpingSearchT(const WarpCore& core, const Views& v, const Position& position) {
  Best best;
  for (int a = 0; a < core.options.alpha_steps; ++a) {
    for (int k = 0; k < core.options.psi_steps; ++k) {
      float total = 0.0f;
      for (int i = 0; i < core.n; ++i) {
        const float s = v.s[static_cast<std::size_t>(i)];
        float m = kInfinity;
        for (int r = 0; r < core.options.rho_steps; ++r) {
          const float d = s - predict<kFused>(v.c.data(), core.n, position(a, r, k, i));
          m = std::min(d * d, m);
        }
        total = total + m;
      }
      best.offer(total, a, 0, k);
    }
  }
  return best;
}

template <typename Position>
Best minWarpingSearch(const WarpCore& core, const Views& v, const Position& position) {
  return core.avx2 ? minWarpingSearchT<true>(core, v, position) : minWarpingSearchT<false>(core, v, position);
}

// Straightforward: φ by trigonometry for every candidate and pixel.
struct TrigPosition {
  const WarpCore& core;
  double operator()(int a, int r, int k, int i) const {
    const double theta = i * kTwoPi / core.n;
    const double phi = theta + displacement(theta, core.alpha[static_cast<std::size_t>(a)],
                                            core.rho[static_cast<std::size_t>(r)]) -
                       core.psi[static_cast<std::size_t>(k)];
    return snapToWholePixel(phi * core.n / kTwoPi);
  }
};

// Fractional-ψ path: the (α, ρ) position table minus the fractional shift of ψ_k.
struct TablePosition {
  const WarpCore& core;
  double operator()(int a, int r, int k, int i) const {
    const double shift_px = static_cast<double>(k) * core.n / core.options.psi_steps;
    return snapToWholePixel(core.position[core.index(a, r) + static_cast<std::size_t>(i)] - shift_px);
  }
};

// Whole-pixel ψ: the pixel and weight the fast kernels read, as a fractional position.
struct ShiftPosition {
  const WarpCore& core;
  double operator()(int a, int r, int k, int i) const {
    const std::size_t idx = core.index(a, r) + static_cast<std::size_t>(i);
    return static_cast<double>(core.n - core.offset[idx] - k * core.psi_stride) + core.weight[idx];
  }
};
}  // namespace


void WarpingOptions::validate() const {
  auto refuse = [](const std::string& field, const std::string& expected, const std::string& got) {
    throw InvalidArgument("WarpingOptions: " + field + ": expected " + expected + ", got " + got);
  };
  if (alpha_steps < 1) refuse("alpha_steps", "at least 1", std::to_string(alpha_steps));
  if (psi_steps < 1) refuse("psi_steps", "at least 1", std::to_string(psi_steps));
  if (rho_steps < 2) refuse("rho_steps", "at least 2", std::to_string(rho_steps));
  if (!(rho_max > 0.0 && rho_max < 1.0)) refuse("rho_max", "a number in (0, 1)", num(rho_max));
  if (!(blur_sigma_px >= 0.0) || !std::isfinite(blur_sigma_px)) {
    refuse("blur_sigma_px", "a finite number >= 0", num(blur_sigma_px));
  }
}

double warpedBearing(double theta_rad, double alpha_rad, double psi_rad, double distance_ratio) {
  return wrapAngle(theta_rad + displacement(theta_rad, alpha_rad, distance_ratio) - psi_rad);
}

double homeDirection(double alpha_rad, double psi_rad) { return wrapAngle(alpha_rad + kPi - psi_rad); }

struct ImageWarping::Impl {
  WarpCore core;
  Impl(int pixels, const WarpingOptions& options, WarpingKernel kernel)
      : core(pixels, options, kernel, "ImageWarping") {}
};

ImageWarping::ImageWarping(int pixels, const WarpingOptions& options, WarpingKernel kernel)
    : impl_(std::make_shared<const Impl>(pixels, options, kernel)) {}

std::string ImageWarping::kernelName() const { return impl_->core.kernelName(); }

HomingEstimate ImageWarping::estimate(const Snapshot& home, const Snapshot& current) const {
  const WarpCore& core = impl_->core;
  const Views v = prepareViews(core, home, current, CurrentScaling::kOwn, "ImageWarping::estimate");
  if (core.psi_stride == 0) {
    const TablePosition position{core};
    const Best best = warpingSearch(core, v, true, position);
    return core.result(best.a, best.r, best.k, warpingSsd(core, v, best.a, best.r, best.k, position));
  }
  std::vector<float> key(static_cast<std::size_t>(core.padded));
  Best best;
#if VGN_WARPING_AVX2
  if (core.avx2) {
    warpingScanAvx2(core, v, key.data(), &best);
  } else {
    warpingScanPortable(core, v, key.data(), &best);
  }
#else
  warpingScanPortable(core, v, key.data(), &best);
#endif
  const double ssd = warpingSsd(core, v, best.a, best.r, best.k, ShiftPosition{core});
  return core.result(best.a, best.r, best.k, ssd);
}

HomingEstimate ImageWarping::estimateStraightforward(const Snapshot& home, const Snapshot& current) const {
  const WarpCore& core = impl_->core;
  const Views v =
      prepareViews(core, home, current, CurrentScaling::kOwn, "ImageWarping::estimateStraightforward");
  const TrigPosition position{core};
  const Best best = warpingSearch(core, v, false, position);
  return core.result(best.a, best.r, best.k, warpingSsd(core, v, best.a, best.r, best.k, position));
}

struct MinWarping::Impl {
  WarpCore core;
  Impl(int pixels, const WarpingOptions& options, WarpingKernel kernel)
      : core(pixels, options, kernel, "MinWarping") {}
};

MinWarping::MinWarping(int pixels, const WarpingOptions& options, WarpingKernel kernel)
    : impl_(std::make_shared<const Impl>(pixels, options, kernel)) {}

std::string MinWarping::kernelName() const { return impl_->core.kernelName(); }

HomingEstimate MinWarping::estimate(const Snapshot& home, const Snapshot& current) const {
  const WarpCore& core = impl_->core;
  const Views v = prepareViews(core, home, current, CurrentScaling::kSnapshot, "MinWarping::estimate");
  if (core.psi_stride == 0) {
    const TablePosition position{core};
    const Best best = minWarpingSearch(core, v, position);
    return core.result(best.a, refitRho(core, v, best.a, best.k, position), best.k, best.value);
  }
  std::vector<float> total(static_cast<std::size_t>(core.padded));
  Best best;
#if VGN_WARPING_AVX2
  if (core.avx2) {
    minWarpingScanAvx2(core, v, total.data(), &best);
  } else {
    minWarpingScanPortable(core, v, total.data(), &best);
  }
#else
  minWarpingScanPortable(core, v, total.data(), &best);
#endif
  return core.result(best.a, refitRho(core, v, best.a, best.k, ShiftPosition{core}), best.k, best.value);
}

HomingEstimate MinWarping::estimateStraightforward(const Snapshot& home, const Snapshot& current) const {
  const WarpCore& core = impl_->core;
  const Views v =
      prepareViews(core, home, current, CurrentScaling::kSnapshot, "MinWarping::estimateStraightforward");
  const TrigPosition position{core};
  const Best best = minWarpingSearch(core, v, position);
  return core.result(best.a, refitRho(core, v, best.a, best.k, position), best.k, best.value);
}

std::unique_ptr<SnapshotHoming> makeSnapshotHoming(const std::string& method, int pixels,
                                                   const WarpingOptions& options) {
  if (method == "warping") return std::make_unique<ImageWarping>(pixels, options);
  if (method == "min-warping") return std::make_unique<MinWarping>(pixels, options);
  throw InvalidArgument("makeSnapshotHoming: method: expected \"warping\" or \"min-warping\", got \"" +
                        method + "\"");
}

void parseWarpingOptions(const YamlReader& w, WarpingOptions* options) {
  options->alpha_steps = w.positiveInt("alpha_steps", options->alpha_steps);
  options->psi_steps = w.positiveInt("psi_steps", options->psi_steps);
  options->rho_steps = w.positiveInt("rho_steps", options->rho_steps);
  options->rho_max = w.unitDouble("rho_max", options->rho_max);
  options->blur_sigma_px = w.nonNegativeDouble("blur_sigma_px", options->blur_sigma_px);
  w.finish();
}

}  // namespace vgn

