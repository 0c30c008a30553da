// Scene-based homing by image warping (Franz et al. 1998; paper eq. 1; notes §1) and min-warping
// (Möller 2009) on circular 1-D snapshots, pixel n at bearing θ_n = n·2π/N counter-clockwise (REP-103).
//
// Images: blurred, mean-subtracted and scaled to unit variance (float). A hypothesis (α, ψ, ρ) predicts
// the snapshot from the current view C as Ŝ(θ_n) = C(φ(θ_n)),
// φ(θ) = θ + atan2(ρ sin(θ−α), 1 − ρ cos(θ−α)) − ψ, read with circular linear interpolation at the
// fractional pixel φ·N/2π.
//
// Fast path (psi_steps divides N, so ψ_k is a shift by a whole number of pixels). For each (α, ρ) the
// table holds, per pixel n, the integer part i_n and weight w_n of f_n = n + atan2(…)·N/2π. For a shift
// by k pixels
//   Ŝ_k(n) = C[i_n − k] + w_n·(C[i_n − k + 1] − C[i_n − k]).
// With the reversed view R[m] = C[(−m) mod N] and its slope D[m] = R[m − 1] − R[m], both stored for
// m in [0, N + P] (P = the shift count padded to whole blocks of 24), this is
//   Ŝ_k(n) = R[o_n + k] + w_n·D[o_n + k],  o_n = N − i_n in [1, N],
// so for a fixed n consecutive shifts k read consecutive memory. The kernel holds the SSD accumulators
// of 24 shifts in SIMD registers, runs over n (branch-free), and writes the 24 sums. Min-warping runs
// the ρ loop inside, keeping a running minimum per shift.
//
// Fractional pixel positions within 1e-9 px of a whole pixel are taken as that pixel in every path, so
// the table-based and the straightforward (trigonometry per candidate) searches read the same pixels
// with the same weights and do the same float operations in the same order (per candidate the SSD is
// summed over n = 0…N−1): their minima and SSDs agree.
#include "view_graph_nav/vision/warping.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/vision/snapshot_ops.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define VGN_WARPING_AVX2 1
#else
#define VGN_WARPING_AVX2 0
#endif

#define VGN_ALWAYS_INLINE inline __attribute__((always_inline))

namespace vgn {
namespace {

constexpr int kBlock = 24;  // shifts per kernel call
constexpr double kWholePixelTolerance = 1e-9;
constexpr long long kMaxTableEntries = 100'000'000;
constexpr float kInfinity = std::numeric_limits<float>::infinity();

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

inline int wrapIndex(long long i, int n) {
  const long long r = i % n;
  return static_cast<int>(r < 0 ? r + n : r);
}

inline double snapToWholePixel(double x) {
  const double nearest = std::round(x);
  return std::fabs(x - nearest) < kWholePixelTolerance ? nearest : x;
}

// Squared difference between s and C read at the fractional pixel x (already snapped), with the same
// float operations as the SIMD kernels.
inline float squaredTerm(const float* c, int n, double x, float s) {
  double fl = std::floor(x);
  float w = static_cast<float>(x - fl);
  if (w >= 1.0f) {  // x just below a whole pixel, rounded up by the float conversion (as in the tables)
    fl += 1.0;
    w = 0.0f;
  }
  const int i0 = wrapIndex(static_cast<long long>(fl), n);
  const int i1 = i0 + 1 == n ? 0 : i0 + 1;
  const float c0 = c[i0];
  const float v = s - (c0 + w * (c[i1] - c0));
  return v * v;
}

// Displacement atan2(ρ sin(θ−α), 1 − ρ cos(θ−α)) of the equal-distance warping (notes §1).
inline double displacement(double theta, double alpha, double rho) {
  return std::atan2(rho * std::sin(theta - alpha), 1.0 - rho * std::cos(theta - alpha));
}

#if VGN_WARPING_AVX2
bool cpuHasAvx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
}
#endif

// The immutable search set-up shared by both methods: grids and gather tables.
struct WarpCore {
  int n = 0;
  WarpingOptions options;
  bool avx2 = false;
  std::vector<double> alpha;
  std::vector<double> psi;
  std::vector<double> rho;
  int psi_stride = 0;  // N / psi_steps when ψ is a whole-pixel shift, else 0
  int padded = 0;      // P: shifts computed per (α, ρ) on the fast path, a multiple of kBlock ≥ N
  // Per (α_a, ρ_r, pixel i), at index (a·rho_steps + r)·N + i.
  std::vector<int> offset;        // o = N − i0 (fast path)
  std::vector<float> weight;      // w (fast path)
  std::vector<double> position;   // f, snapped (fractional-ψ path)

  WarpCore(int pixels, const WarpingOptions& opts, WarpingKernel kernel, const std::string& who)
      : n(pixels), options(opts) {
    if (pixels < 2) throw InvalidArgument(who + ": pixels must be at least 2, got " + std::to_string(pixels));
    options.validate();
    const long long entries = 1LL * options.alpha_steps * options.rho_steps * pixels;
    if (entries > kMaxTableEntries) {
      throw InvalidArgument(who + ": alpha_steps × rho_steps × pixels = " + std::to_string(entries) +
                            " exceeds the table limit " + std::to_string(kMaxTableEntries));
    }
#if VGN_WARPING_AVX2
    avx2 = kernel == WarpingKernel::kAuto && cpuHasAvx2();
#else
    (void)kernel;
#endif
    for (int a = 0; a < options.alpha_steps; ++a) alpha.push_back(a * kTwoPi / options.alpha_steps);
    for (int k = 0; k < options.psi_steps; ++k) psi.push_back(k * kTwoPi / options.psi_steps);
    for (int r = 0; r < options.rho_steps; ++r) rho.push_back(r * options.rho_max / (options.rho_steps - 1));
    psi_stride = n % options.psi_steps == 0 ? n / options.psi_steps : 0;
    padded = (n + kBlock - 1) / kBlock * kBlock;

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
          const double f = snapToWholePixel(i + displacement(i * kTwoPi / n, alpha[a], rho[r]) * px_per_rad);
          if (psi_stride > 0) {
            double fl = std::floor(f);
            float w = static_cast<float>(f - fl);
            if (w >= 1.0f) {  // as in squaredTerm
              fl += 1.0;
              w = 0.0f;
            }
            weight[idx] = w;
            offset[idx] = n - wrapIndex(static_cast<long long>(fl), n);
          } else {
            position[idx] = f;
          }
        }
      }
    }
  }

  std::size_t index(int a, int r) const {
    return (static_cast<std::size_t>(a) * static_cast<std::size_t>(options.rho_steps) +
            static_cast<std::size_t>(r)) *
           static_cast<std::size_t>(n);
  }

  std::string kernelName() const { return avx2 ? "avx2" : "portable"; }

  HomingEstimate result(int a, int r, int k, float ssd) const {
    HomingEstimate e;
    e.alpha_rad = wrapAngle(alpha[static_cast<std::size_t>(a)]);
    e.psi_rad = wrapAngle(psi[static_cast<std::size_t>(k)]);
    e.distance_ratio = rho[static_cast<std::size_t>(r)];
    e.home_direction_rad = homeDirection(e.alpha_rad, e.psi_rad);
    e.ssd = ssd;
    e.similarity = 1.0 - e.ssd / (2.0 * n);
    return e;
  }
};

// The first strict minimum in visiting order.
struct Best {
  float ssd = kInfinity;
  int a = 0;
  int r = 0;
  int k = 0;
  void offer(float value, int a_, int r_, int k_) {
    if (value < ssd) {
      ssd = value;
      a = a_;
      r = r_;
      k = k_;
    }
  }
};

// Blurred, mean-free, unit-variance image (norm √N), in float.
std::vector<float> prepare(const Snapshot& s, double sigma_px, const std::string& what) {
  Snapshot z;
  try {
    z = normalized(blurred(s, sigma_px));
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(what + ": " + e.what());
  }
  const double scale = std::sqrt(static_cast<double>(s.size()));
  std::vector<float> out(z.values.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<float>(z.values[i] * scale);
  return out;
}

struct Views {
  std::vector<float> s;      // snapshot (home)
  std::vector<float> c;      // current view
  std::vector<float> rev;    // R[m] = C[(−m) mod N] (fast path)
  std::vector<float> slope;  // D[m] = R[m − 1] − R[m] (fast path)
};

Views prepareViews(const WarpCore& core, const Snapshot& home, const Snapshot& current, const std::string& who) {
  requireValidSnapshot(home, (who + ": home").c_str());
  requireValidSnapshot(current, (who + ": current").c_str());
  if (home.size() != current.size()) {
    throw InvalidArgument(who + ": snapshot sizes differ (home " + std::to_string(home.size()) + ", current " +
                          std::to_string(current.size()) + ")");
  }
  if (home.size() != core.n) {
    throw InvalidArgument(who + ": snapshots have " + std::to_string(home.size()) +
                          " pixels, the search was built for " + std::to_string(core.n));
  }
  Views v;
  v.s = prepare(home, core.options.blur_sigma_px, who + ": home");
  v.c = prepare(current, core.options.blur_sigma_px, who + ": current");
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

// SIMD kernels on W-float registers (GCC/Clang vector extensions). Everything here is force-inlined
// into the scan functions below, which are compiled once for the portable target (W = 4: SSE2 on
// x86-64, NEON elsewhere) and, on x86-64, once with target("avx2") (W = 8). Vectors are never passed by
// value across a function boundary.
typedef float Float4 __attribute__((vector_size(16)));
typedef int Int4 __attribute__((vector_size(16)));
typedef float Float8 __attribute__((vector_size(32)));
typedef int Int8 __attribute__((vector_size(32)));
template <int W>
struct VectorTypes;
template <>
struct VectorTypes<4> {
  using Lane = Float4;
  using Mask = Int4;
};
template <>
struct VectorTypes<8> {
  using Lane = Float8;
  using Mask = Int8;
};

template <int W>
struct Simd {
  using Lane = typename VectorTypes<W>::Lane;
  using Mask = typename VectorTypes<W>::Mask;
  static constexpr int kLanes = kBlock / W;
  static_assert(kBlock % W == 0, "the block must hold whole registers");

  static VGN_ALWAYS_INLINE void load(Lane* v, const float* p) { std::memcpy(v, p, sizeof(Lane)); }
  static VGN_ALWAYS_INLINE void store(float* p, const Lane& v) { std::memcpy(p, &v, sizeof(Lane)); }
  // Broadcast of x to every lane (one shuffle; a scalar-to-vector conversion expands element by element).
  static VGN_ALWAYS_INLINE void splat(Lane* v, float x) {
    Lane e = {};
    e[0] = x;
#if defined(__clang__)
    if constexpr (W == 4) {
      *v = __builtin_shufflevector(e, e, 0, 0, 0, 0);
    } else {
      *v = __builtin_shufflevector(e, e, 0, 0, 0, 0, 0, 0, 0, 0);
    }
#else
    *v = __builtin_shuffle(e, Mask{});
#endif
  }
  // Lane-wise minimum by a compare mask and bit selection (a vector ?: is scalarised by some compilers).
  static VGN_ALWAYS_INLINE void minInPlace(Lane* m, const Lane& x) {
    const Mask take = x < *m;  // all ones where x < m
    *m = reinterpret_cast<Lane>((reinterpret_cast<Mask>(x) & take) | (reinterpret_cast<Mask>(*m) & ~take));
  }

  // out[k0 + j] = Σ_i (S_i − (R[o_i + k0 + j] + w_i·D[o_i + k0 + j]))² for j in [0, kBlock).
  static VGN_ALWAYS_INLINE void warpBlock(const float* s, const int* o, const float* w, int n, const float* rev,
                                          const float* slope, int k0, float* out) {
    Lane acc[kLanes] = {};
    for (int i = 0; i < n; ++i) {
      Lane sv, wv;
      splat(&sv, s[i]);
      splat(&wv, w[i]);
      const float* rp = rev + o[i] + k0;
      const float* dp = slope + o[i] + k0;
#pragma GCC unroll 8
      for (int l = 0; l < kLanes; ++l) {
        Lane r, d;
        load(&r, rp + l * W);
        load(&d, dp + l * W);
        const Lane v = sv - (r + wv * d);
        acc[l] += v * v;
      }
    }
#pragma GCC unroll 8
    for (int l = 0; l < kLanes; ++l) store(out + k0 + l * W, acc[l]);
  }

  // Min-warping, one α: out[k0 + j] = Σ_i min_r (S_i − (R[o_ri + k0 + j] + w_ri·D[o_ri + k0 + j]))² for j
  // in [0, kBlock), with o_ri = o[r·n + i], w_ri = w[r·n + i] (the tables of (α, ρ_r)).
  static VGN_ALWAYS_INLINE void minWarpBlock(const float* s, const int* o, const float* w, int n, int rho_steps,
                                             const float* rev, const float* slope, int k0, float* out) {
    Lane acc[kLanes] = {};
    for (int i = 0; i < n; ++i) {
      Lane sv, m[kLanes];
      splat(&sv, s[i]);
#pragma GCC unroll 8
      for (int l = 0; l < kLanes; ++l) splat(&m[l], kInfinity);
      for (int r = 0; r < rho_steps; ++r) {
        const int j = r * n + i;
        Lane wv;
        splat(&wv, w[j]);
        const float* rp = rev + o[j] + k0;
        const float* dp = slope + o[j] + k0;
#pragma GCC unroll 8
        for (int l = 0; l < kLanes; ++l) {
          Lane rr, d;
          load(&rr, rp + l * W);
          load(&d, dp + l * W);
          const Lane v = sv - (rr + wv * d);
          minInPlace(&m[l], v * v);
        }
      }
#pragma GCC unroll 8
      for (int l = 0; l < kLanes; ++l) acc[l] += m[l];
    }
#pragma GCC unroll 8
    for (int l = 0; l < kLanes; ++l) store(out + k0 + l * W, acc[l]);
  }
};

// Table-based warping over every (α, ρ) and whole-pixel ψ. `acc` has core.padded floats.
template <int W>
VGN_ALWAYS_INLINE void warpingScan(const WarpCore& core, const Views& v, float* acc, Best* best) {
  for (int a = 0; a < core.options.alpha_steps; ++a) {
    for (int r = 0; r < core.options.rho_steps; ++r) {
      // At ρ = 0 the warp is the identity for every α: the same SSDs as (α_0, ρ_0), visited first.
      if (r == 0 && a > 0) continue;
      const std::size_t idx = core.index(a, r);
      for (int k0 = 0; k0 < core.padded; k0 += kBlock) {
        Simd<W>::warpBlock(v.s.data(), &core.offset[idx], &core.weight[idx], core.n, v.rev.data(), v.slope.data(),
                           k0, acc);
      }
      for (int k = 0; k < core.options.psi_steps; ++k) best->offer(acc[k * core.psi_stride], a, r, k);
    }
  }
}

// Table-based min-warping over every α and whole-pixel ψ. `total` has core.padded floats.
template <int W>
VGN_ALWAYS_INLINE void minWarpingScan(const WarpCore& core, const Views& v, float* total, Best* best) {
  for (int a = 0; a < core.options.alpha_steps; ++a) {
    const std::size_t idx = core.index(a, 0);
    for (int k0 = 0; k0 < core.padded; k0 += kBlock) {
      Simd<W>::minWarpBlock(v.s.data(), &core.offset[idx], &core.weight[idx], core.n, core.options.rho_steps,
                            v.rev.data(), v.slope.data(), k0, total);
    }
    for (int k = 0; k < core.options.psi_steps; ++k) best->offer(total[k * core.psi_stride], a, 0, k);
  }
}

void warpingScanPortable(const WarpCore& core, const Views& v, float* acc, Best* best) {
  warpingScan<4>(core, v, acc, best);
}
void minWarpingScanPortable(const WarpCore& core, const Views& v, float* total, Best* best) {
  minWarpingScan<4>(core, v, total, best);
}
#if VGN_WARPING_AVX2
__attribute__((target("avx2"))) void warpingScanAvx2(const WarpCore& core, const Views& v, float* acc,
                                                     Best* best) {
  warpingScan<8>(core, v, acc, best);
}
__attribute__((target("avx2"))) void minWarpingScanAvx2(const WarpCore& core, const Views& v, float* total,
                                                        Best* best) {
  minWarpingScan<8>(core, v, total, best);
}
#endif

// Warping search over all candidates, pixel i of candidate (a, r, k) read at position(a, r, k, i).
template <typename Position>
Best warpingSearch(const WarpCore& core, const Views& v, bool skip_identity_repeats, Position position) {
  Best best;
  for (int a = 0; a < core.options.alpha_steps; ++a) {
    for (int r = 0; r < core.options.rho_steps; ++r) {
      if (skip_identity_repeats && r == 0 && a > 0) continue;  // see warpingScan
      for (int k = 0; k < core.options.psi_steps; ++k) {
        float acc = 0.0f;
        for (int i = 0; i < core.n; ++i) acc += squaredTerm(v.c.data(), core.n, position(a, r, k, i), v.s[i]);
        best.offer(acc, a, r, k);
      }
    }
  }
  return best;
}

// Min-warping search: D(α, ψ) = Σ_i min_ρ term, over all (α, ψ).
template <typename Position>
Best minWarpingSearch(const WarpCore& core, const Views& v, Position position) {
  Best best;
  for (int a = 0; a < core.options.alpha_steps; ++a) {
    for (int k = 0; k < core.options.psi_steps; ++k) {
      float total = 0.0f;
      for (int i = 0; i < core.n; ++i) {
        float m = kInfinity;
        for (int r = 0; r < core.options.rho_steps; ++r) {
          m = std::min(m, squaredTerm(v.c.data(), core.n, position(a, r, k, i), v.s[i]));
        }
        total += m;
      }
      best.offer(total, a, 0, k);
    }
  }
  return best;
}

// The ρ index minimising the single-ρ warping SSD at (α_a, ψ_k) (first strict minimum).
template <typename Position>
int refitRho(const WarpCore& core, const Views& v, int a, int k, Position position) {
  Best best;
  for (int r = 0; r < core.options.rho_steps; ++r) {
    float acc = 0.0f;
    for (int i = 0; i < core.n; ++i) acc += squaredTerm(v.c.data(), core.n, position(a, r, k, i), v.s[i]);
    best.offer(acc, a, r, k);
  }
  return best.r;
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

// Whole-pixel ψ: the pixel and weight the fast kernel reads, as a fractional position.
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
  const Views v = prepareViews(core, home, current, "ImageWarping::estimate");
  Best best;
  if (core.psi_stride == 0) {
    best = warpingSearch(core, v, true, TablePosition{core});
  } else {
    std::vector<float> acc(static_cast<std::size_t>(core.padded));
#if VGN_WARPING_AVX2
    if (core.avx2) {
      warpingScanAvx2(core, v, acc.data(), &best);
    } else {
      warpingScanPortable(core, v, acc.data(), &best);
    }
#else
    warpingScanPortable(core, v, acc.data(), &best);
#endif
  }
  return core.result(best.a, best.r, best.k, best.ssd);
}

HomingEstimate ImageWarping::estimateStraightforward(const Snapshot& home, const Snapshot& current) const {
  const WarpCore& core = impl_->core;
  const Views v = prepareViews(core, home, current, "ImageWarping::estimateStraightforward");
  const Best best = warpingSearch(core, v, false, TrigPosition{core});
  return core.result(best.a, best.r, best.k, best.ssd);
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
  const Views v = prepareViews(core, home, current, "MinWarping::estimate");
  if (core.psi_stride == 0) {
    const Best best = minWarpingSearch(core, v, TablePosition{core});
    return core.result(best.a, refitRho(core, v, best.a, best.k, TablePosition{core}), best.k, best.ssd);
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
  return core.result(best.a, refitRho(core, v, best.a, best.k, ShiftPosition{core}), best.k, best.ssd);
}

HomingEstimate MinWarping::estimateStraightforward(const Snapshot& home, const Snapshot& current) const {
  const WarpCore& core = impl_->core;
  const Views v = prepareViews(core, home, current, "MinWarping::estimateStraightforward");
  const Best best = minWarpingSearch(core, v, TrigPosition{core});
  return core.result(best.a, refitRho(core, v, best.a, best.k, TrigPosition{core}), best.k, best.ssd);
}

std::unique_ptr<SnapshotHoming> makeSnapshotHoming(const std::string& method, int pixels,
                                                   const WarpingOptions& options) {
  if (method == "warping") return std::make_unique<ImageWarping>(pixels, options);
  if (method == "min-warping") return std::make_unique<MinWarping>(pixels, options);
  throw InvalidArgument("makeSnapshotHoming: method: expected \"warping\" or \"min-warping\", got \"" + method +
                        "\"");
}

}  // namespace vgn
