// Internals of the warping search shared by its translation units: the API and scalar searches
// (warping.cpp), the grids and gather tables (warping_tables.cpp), the portable 4-wide kernels
// (warping_kernels_portable.cpp) and the AVX2 + FMA kernels (warping_kernels_avx2.cpp). See warping.cpp
// for the method. Private to the vision library: not installed.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/vision/snapshot.h"
#include "view_graph_nav/vision/warping.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define VGN_WARPING_AVX2 1
#include <immintrin.h>
#else
#define VGN_WARPING_AVX2 0
#endif

#define VGN_ALWAYS_INLINE inline __attribute__((always_inline))

namespace vgn {
namespace warping_detail {

constexpr int kPadding = 24;  // P is a multiple of both kernels' blocks
constexpr double kWholePixelTolerance = 1e-9;
constexpr float kFlatFraction = 1e-6f;  // N Σp² − (Σp)² below this × N² counts as a flat prediction
constexpr long long kMaxTableEntries = 100'000'000;
constexpr float kInfinity = std::numeric_limits<float>::infinity();

inline int wrapIndex(long long i, int n) {
  const long long r = i % n;
  return static_cast<int>(r < 0 ? r + n : r);
}

inline double snapToWholePixel(double x) {
  const double nearest = std::round(x);
  return std::fabs(x - nearest) < kWholePixelTolerance ? nearest : x;
}

// Displacement atan2(ρ sin(θ−α), 1 − ρ cos(θ−α)) of the equal-distance warping (notes §1).
inline double displacement(double theta, double alpha, double rho) {
  return std::atan2(rho * std::sin(theta - alpha), 1.0 - rho * std::cos(theta - alpha));
}

// Integer part and float weight of a fractional pixel; a weight rounded up to 1 by the float conversion
// moves to the next pixel with weight 0 (the same rule in the tables and the scalar code).
inline void splitPosition(double x, int n, int* i0, float* w) {
  double fl = std::floor(x);
  *w = static_cast<float>(x - fl);
  if (*w >= 1.0f) {
    fl += 1.0;
    *w = 0.0f;
  }
  *i0 = wrapIndex(static_cast<long long>(fl), n);
}

// ----- Scalar arithmetic, in the order of the kernels -----------------------------------------------

struct Sums {
  float sp = 0.0f;  // Σ s p
  float pp = 0.0f;  // Σ p²
  float ps = 0.0f;  // Σ p
};

// The prediction read at the fractional pixel x (snapped) of the current view c.
template <bool kFused>
inline float predict(const float* c, int n, double x) {
  int i0;
  float w;
  splitPosition(x, n, &i0, &w);
  const int i1 = i0 + 1 == n ? 0 : i0 + 1;
  const float c0 = c[i0];
  const float d = c[i1] - c0;
  return kFused ? std::fma(w, d, c0) : c0 + w * d;
}

template <bool kFused>
inline void accumulate(Sums* z, float s, float p) {
  if (kFused) {
    z->sp = std::fma(s, p, z->sp);
    z->pp = std::fma(p, p, z->pp);
  } else {
    z->sp = z->sp + s * p;
    z->pp = z->pp + p * p;
  }
  z->ps = z->ps + p;
}

inline float flatThreshold(int n) { return kFlatFraction * static_cast<float>(n) * static_cast<float>(n); }

// N Σp² − (Σp)², written as an explicit fused multiply-subtract in the fused mode (so no compiler
// contraction can make the kernels and the scalar code differ).
template <bool kFused>
inline float nccDenominator(const Sums& z, int n) {
  const float b = z.ps * z.ps;
  if (kFused) return std::fma(static_cast<float>(n), z.pp, -b);
  const float a = static_cast<float>(n) * z.pp;
  return a - b;
}

// The selection key NCC·|NCC| (0 for a flat prediction).
template <bool kFused>
inline float nccKey(const Sums& z, int n) {
  const float denom = nccDenominator<kFused>(z, n);
  return denom > flatThreshold(n) ? z.sp * std::fabs(z.sp) / denom : 0.0f;
}

template <bool kFused>
inline double ncc(const Sums& z, int n) {
  const float denom = nccDenominator<kFused>(z, n);
  return denom > flatThreshold(n) ? std::clamp(z.sp / std::sqrt(static_cast<double>(denom)), -1.0, 1.0) : 0.0;
}

// ----- The immutable set-up shared by both methods: grids and gather tables -------------------------

struct WarpCore {
  int n = 0;
  WarpingOptions options;
  bool avx2 = false;  // dispatch to the AVX2 kernels (fused multiply-adds everywhere then)
  std::vector<double> alpha;
  std::vector<double> psi;
  std::vector<double> rho;
  int psi_stride = 0;  // N / psi_steps when ψ is a whole-pixel shift, else 0
  int padded = 0;      // P: shifts computed per (α, ρ) on the fast path
  // Per (α_a, ρ_r, pixel i), at index (a·rho_steps + r)·N + i.
  std::vector<int> offset;        // o = N − i0 (fast path)
  std::vector<float> weight;      // w (fast path)
  std::vector<double> position;   // f, snapped (fractional-ψ path)

  // Builds the grids and the gather tables (warping_tables.cpp); throws InvalidArgument.
  WarpCore(int pixels, const WarpingOptions& opts, WarpingKernel kernel, const std::string& who);


  std::size_t index(int a, int r) const {
    return (static_cast<std::size_t>(a) * static_cast<std::size_t>(options.rho_steps) +
            static_cast<std::size_t>(r)) *
           static_cast<std::size_t>(n);
  }

  std::string kernelName() const { return avx2 ? "avx2" : "portable"; }

  HomingEstimate result(int a, int r, int k, double ssd) const {
    HomingEstimate e;
    e.alpha_rad = wrapAngle(alpha[static_cast<std::size_t>(a)]);
    e.psi_rad = wrapAngle(psi[static_cast<std::size_t>(k)]);
    e.distance_ratio = rho[static_cast<std::size_t>(r)];
    e.home_direction_rad = homeDirection(e.alpha_rad, e.psi_rad);
    e.ssd = ssd;
    e.similarity = 1.0 - ssd / (2.0 * n);
    return e;
  }
};

// The first strict minimum in visiting order (warping offers −key).
struct Best {
  float value = kInfinity;
  int a = 0;
  int r = 0;
  int k = 0;
  void offer(float v, int a_, int r_, int k_) {
    if (v < value) {
      value = v;
      a = a_;
      r = r_;
      k = k_;
    }
  }
};

// How the current view is scaled: by its own mean and variance (warping, whose NCC objective does not
// depend on it), or by those of the snapshot (min-warping: then the true hypothesis reproduces the
// snapshot's grey levels, which a separately normalised view does not, see the file comment).
enum class CurrentScaling { kOwn, kSnapshot };

struct Views {
  std::vector<float> s;      // snapshot (home)
  std::vector<float> c;      // current view
  std::vector<float> rev;    // R[m] = C[(−m) mod N] (fast path)
  std::vector<float> slope;  // D[m] = R[m − 1] − R[m] (fast path)
};

// Blurs, normalises and checks both snapshots (warping_tables.cpp); throws InvalidArgument naming `who`.
Views prepareViews(const WarpCore& core, const Snapshot& home, const Snapshot& current,
                   CurrentScaling scaling, const std::string& who);

// The fast-path scans over all (α, ρ) on whole-pixel shifts: the first strict minimum of −key
// (warping) or of the per-shift minimum over ρ (min-warping) goes to *best; key / total are scratch
// of core.padded floats.
void warpingScanPortable(const WarpCore& core, const Views& v, float* key, Best* best);
void minWarpingScanPortable(const WarpCore& core, const Views& v, float* total, Best* best);
#if VGN_WARPING_AVX2
__attribute__((target("avx2,fma"))) void warpingScanAvx2(const WarpCore& core, const Views& v, float* key,
                                                         Best* best);
__attribute__((target("avx2,fma"))) void minWarpingScanAvx2(const WarpCore& core, const Views& v,
                                                            float* total, Best* best);
#endif

}  // namespace warping_detail
}  // namespace vgn
