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
#include "view_graph_nav/vision/warping.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/yaml_params.h"
#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/vision/snapshot_ops.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define VGN_WARPING_AVX2 1
#include <immintrin.h>
#else
#define VGN_WARPING_AVX2 0
#endif

#define VGN_ALWAYS_INLINE inline __attribute__((always_inline))

namespace vgn {
namespace {

constexpr int kPadding = 24;  // P is a multiple of both kernels' blocks
constexpr double kWholePixelTolerance = 1e-9;
constexpr float kFlatFraction = 1e-6f;  // N Σp² − (Σp)² below this × N² counts as a flat prediction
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

#if VGN_WARPING_AVX2
bool cpuHasAvx2Fma() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}
#endif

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

// Blurred image, affinely mapped to float by (x − offset)·gain.
std::vector<float> toFloat(const Snapshot& b, double offset, double gain) {
  std::vector<float> out(b.values.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<float>((b.values[i] - offset) * gain);
  return out;
}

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

// ----- Portable kernels: 4-float vectors (GCC/Clang vector extensions; SSE2 on x86-64, NEON on ARM) --

typedef float Float4 __attribute__((vector_size(16)));
typedef int Int4 __attribute__((vector_size(16)));
constexpr int kPortableLanes = 3;
constexpr int kPortableBlock = 4 * kPortableLanes;  // 12 shifts per call

VGN_ALWAYS_INLINE void load4(Float4* v, const float* p) { std::memcpy(v, p, sizeof(Float4)); }
VGN_ALWAYS_INLINE void store4(float* p, const Float4& v) { std::memcpy(p, &v, sizeof(Float4)); }
VGN_ALWAYS_INLINE Float4 splat4(float x) { return Float4{x, x, x, x}; }
VGN_ALWAYS_INLINE Float4 select4(const Int4& mask, const Float4& yes, const Float4& no) {
  const Int4 bits = (reinterpret_cast<Int4>(yes) & mask) | (reinterpret_cast<Int4>(no) & ~mask);
  return reinterpret_cast<Float4>(bits);
}

// key[k0 + j] = NCC·|NCC| of shift k0 + j, j in [0, 12).
void warpBlockPortable(const float* s, const int* o, const float* w, int n, const float* rev,
                       const float* slope, int k0, float* key) {
  Float4 sp[kPortableLanes] = {}, pp[kPortableLanes] = {}, ps[kPortableLanes] = {};
  for (int i = 0; i < n; ++i) {
    const Float4 sv = splat4(s[i]);
    const Float4 wv = splat4(w[i]);
    const float* rp = rev + o[i] + k0;
    const float* dp = slope + o[i] + k0;
#pragma GCC unroll 4
    for (int l = 0; l < kPortableLanes; ++l) {
      Float4 r, d;
      load4(&r, rp + 4 * l);
      load4(&d, dp + 4 * l);
      const Float4 p = r + wv * d;
      sp[l] = sp[l] + sv * p;
      pp[l] = pp[l] + p * p;
      ps[l] = ps[l] + p;
    }
  }
  const Float4 nf = splat4(static_cast<float>(n));
  const Float4 flat = splat4(flatThreshold(n));
  const Int4 abs_mask = {0x7fffffff, 0x7fffffff, 0x7fffffff, 0x7fffffff};
#pragma GCC unroll 4
  for (int l = 0; l < kPortableLanes; ++l) {
    const Float4 denom = nf * pp[l] - ps[l] * ps[l];
    const Float4 abs_sp = reinterpret_cast<Float4>(reinterpret_cast<Int4>(sp[l]) & abs_mask);
    const Float4 q = sp[l] * abs_sp / denom;
    store4(key + k0 + 4 * l, select4(denom > flat, q, Float4{}));
  }
}

// Min-warping, one α: out[k0 + j] = Σ_i min_r (S_i − (R[o_ri + k0 + j] + w_ri·D[o_ri + k0 + j]))², j in
// [0, 12), with o_ri = o[r·n + i], w_ri = w[r·n + i] (the tables of (α, ρ_r)).
void minWarpBlockPortable(const float* s, const int* o, const float* w, int n, int rho_steps,
                          const float* rev, const float* slope, int k0, float* out) {
  Float4 acc[kPortableLanes] = {};
  for (int i = 0; i < n; ++i) {
    const Float4 sv = splat4(s[i]);
    Float4 m[kPortableLanes];
#pragma GCC unroll 4
    for (int l = 0; l < kPortableLanes; ++l) m[l] = splat4(kInfinity);
    for (int r = 0; r < rho_steps; ++r) {
      const int j = r * n + i;
      const Float4 wv = splat4(w[j]);
      const float* rp = rev + o[j] + k0;
      const float* dp = slope + o[j] + k0;
#pragma GCC unroll 4
      for (int l = 0; l < kPortableLanes; ++l) {
        Float4 rr, d;
        load4(&rr, rp + 4 * l);
        load4(&d, dp + 4 * l);
        const Float4 v = sv - (rr + wv * d);
        const Float4 sq = v * v;
        m[l] = select4(sq < m[l], sq, m[l]);
      }
    }
#pragma GCC unroll 4
    for (int l = 0; l < kPortableLanes; ++l) acc[l] = acc[l] + m[l];
  }
#pragma GCC unroll 4
  for (int l = 0; l < kPortableLanes; ++l) store4(out + k0 + 4 * l, acc[l]);
}

void warpingScanPortable(const WarpCore& core, const Views& v, float* key, Best* best) {
  for (int a = 0; a < core.options.alpha_steps; ++a) {
    for (int r = 0; r < core.options.rho_steps; ++r) {
      // At ρ = 0 the warp is the identity for every α: the same keys as (α_0, ρ_0), visited first.
      if (r == 0 && a > 0) continue;
      const std::size_t idx = core.index(a, r);
      for (int k0 = 0; k0 < core.padded; k0 += kPortableBlock) {
        warpBlockPortable(v.s.data(), &core.offset[idx], &core.weight[idx], core.n, v.rev.data(),
                          v.slope.data(), k0, key);
      }
      for (int k = 0; k < core.options.psi_steps; ++k) best->offer(-key[k * core.psi_stride], a, r, k);
    }
  }
}

void minWarpingScanPortable(const WarpCore& core, const Views& v, float* total, Best* best) {
  for (int a = 0; a < core.options.alpha_steps; ++a) {
    const std::size_t idx = core.index(a, 0);
    for (int k0 = 0; k0 < core.padded; k0 += kPortableBlock) {
      minWarpBlockPortable(v.s.data(), &core.offset[idx], &core.weight[idx], core.n, core.options.rho_steps,
                           v.rev.data(), v.slope.data(), k0, total);
    }
    for (int k = 0; k < core.options.psi_steps; ++k) best->offer(total[k * core.psi_stride], a, 0, k);
  }
}

// ----- AVX2 + FMA kernels (x86-64, chosen at run time): 24 shifts per call in three 8-float registers --

#if VGN_WARPING_AVX2
constexpr int kAvxLanes = 3;
constexpr int kAvxBlock = 8 * kAvxLanes;

__attribute__((target("avx2,fma"))) void warpingScanAvx2(const WarpCore& core, const Views& v, float* key,
                                                         Best* best) {
  const int n = core.n;
  const float* s = v.s.data();
  const float* rev = v.rev.data();
  const float* slope = v.slope.data();
  const __m256 nf = _mm256_set1_ps(static_cast<float>(n));
  const __m256 flat = _mm256_set1_ps(flatThreshold(n));
  const __m256 sign = _mm256_set1_ps(-0.0f);
  for (int a = 0; a < core.options.alpha_steps; ++a) {
    for (int r = 0; r < core.options.rho_steps; ++r) {
      if (r == 0 && a > 0) continue;  // see warpingScanPortable
      const std::size_t idx = core.index(a, r);
      const int* o = &core.offset[idx];
      const float* w = &core.weight[idx];
      for (int k0 = 0; k0 < core.padded; k0 += kAvxBlock) {
        __m256 sp[kAvxLanes], pp[kAvxLanes], ps[kAvxLanes];
#pragma GCC unroll 4
        for (int l = 0; l < kAvxLanes; ++l) sp[l] = pp[l] = ps[l] = _mm256_setzero_ps();
        for (int i = 0; i < n; ++i) {
          const __m256 sv = _mm256_set1_ps(s[i]);
          const __m256 wv = _mm256_set1_ps(w[i]);
          const float* rp = rev + o[i] + k0;
          const float* dp = slope + o[i] + k0;
#pragma GCC unroll 4
          for (int l = 0; l < kAvxLanes; ++l) {
            const __m256 p = _mm256_fmadd_ps(wv, _mm256_loadu_ps(dp + 8 * l), _mm256_loadu_ps(rp + 8 * l));
            sp[l] = _mm256_fmadd_ps(sv, p, sp[l]);
            pp[l] = _mm256_fmadd_ps(p, p, pp[l]);
            ps[l] = _mm256_add_ps(ps[l], p);
          }
        }
#pragma GCC unroll 4
        for (int l = 0; l < kAvxLanes; ++l) {
          const __m256 denom = _mm256_fmsub_ps(nf, pp[l], _mm256_mul_ps(ps[l], ps[l]));
          const __m256 q = _mm256_div_ps(_mm256_mul_ps(sp[l], _mm256_andnot_ps(sign, sp[l])), denom);
          _mm256_storeu_ps(key + k0 + 8 * l, _mm256_and_ps(q, _mm256_cmp_ps(denom, flat, _CMP_GT_OQ)));
        }
      }
      for (int k = 0; k < core.options.psi_steps; ++k) best->offer(-key[k * core.psi_stride], a, r, k);
    }
  }
}

__attribute__((target("avx2,fma"))) void minWarpingScanAvx2(const WarpCore& core, const Views& v,
                                                            float* total, Best* best) {
  const int n = core.n;
  const int rho_steps = core.options.rho_steps;
  const float* s = v.s.data();
  const float* rev = v.rev.data();
  const float* slope = v.slope.data();
  for (int a = 0; a < core.options.alpha_steps; ++a) {
    const std::size_t idx = core.index(a, 0);
    const int* o = &core.offset[idx];
    const float* w = &core.weight[idx];
    for (int k0 = 0; k0 < core.padded; k0 += kAvxBlock) {
      __m256 acc[kAvxLanes];
#pragma GCC unroll 4
      for (int l = 0; l < kAvxLanes; ++l) acc[l] = _mm256_setzero_ps();
      for (int i = 0; i < n; ++i) {
        const __m256 sv = _mm256_set1_ps(s[i]);
        __m256 m[kAvxLanes];
#pragma GCC unroll 4
        for (int l = 0; l < kAvxLanes; ++l) m[l] = _mm256_set1_ps(kInfinity);
        for (int r = 0; r < rho_steps; ++r) {
          const int j = r * n + i;
          const __m256 wv = _mm256_set1_ps(w[j]);
          const float* rp = rev + o[j] + k0;
          const float* dp = slope + o[j] + k0;
#pragma GCC unroll 4
          for (int l = 0; l < kAvxLanes; ++l) {
            const __m256 p = _mm256_fmadd_ps(wv, _mm256_loadu_ps(dp + 8 * l), _mm256_loadu_ps(rp + 8 * l));
            const __m256 d = _mm256_sub_ps(sv, p);
            m[l] = _mm256_min_ps(_mm256_mul_ps(d, d), m[l]);
          }
        }
#pragma GCC unroll 4
        for (int l = 0; l < kAvxLanes; ++l) acc[l] = _mm256_add_ps(acc[l], m[l]);
      }
#pragma GCC unroll 4
      for (int l = 0; l < kAvxLanes; ++l) _mm256_storeu_ps(total + k0 + 8 * l, acc[l]);
    }
    for (int k = 0; k < core.options.psi_steps; ++k) best->offer(total[k * core.psi_stride], a, 0, k);
  }
}
#endif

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
  w.rejectUnknownKeys({"alpha_steps", "psi_steps", "rho_steps", "rho_max", "blur_sigma_px"});
  options->alpha_steps = w.positiveInt("alpha_steps", options->alpha_steps);
  options->psi_steps = w.positiveInt("psi_steps", options->psi_steps);
  options->rho_steps = w.positiveInt("rho_steps", options->rho_steps);
  options->rho_max = w.unitDouble("rho_max", options->rho_max);
  options->blur_sigma_px = w.nonNegativeDouble("blur_sigma_px", options->blur_sigma_px);
}

}  // namespace vgn
