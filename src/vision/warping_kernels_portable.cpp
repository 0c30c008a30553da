// Portable kernels of the warping search. See warping.cpp for the method.
#include <cstring>

#include "warping_detail.h"

namespace vgn {
namespace warping_detail {
namespace {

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

}  // namespace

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

}  // namespace warping_detail
}  // namespace vgn
