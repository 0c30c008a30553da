// AVX2 + FMA kernels of the warping search, compiled with the target attribute and chosen at run
// time. See warping.cpp for the method.
#include "warping_detail.h"

#if VGN_WARPING_AVX2
#include <immintrin.h>
#endif

namespace vgn {
namespace warping_detail {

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

}  // namespace warping_detail
}  // namespace vgn
