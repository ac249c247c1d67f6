// SIMD wrappers shared by the batch kernels (stokeslet_batch.cpp, correction_entries.cpp):
// one vector type Vd of kW doubles, AVX-512 or AVX2+FMA, chosen at compile time; neither
// defined means the scalar fallbacks. 1/r comes from the hardware estimate refined by two
// Newton steps y ← y (3 − r² y²)/2 (AVX-512: 14-bit estimate; AVX2: 12-bit float estimate),
// ~1e-16 relative; the single-precision forms (Vf) one step, ~2e-7. Internal to the kernels; include only from
// kernels/*.cpp.
#pragma once

// GCC 12's AVX-512 headers trip -Wmaybe-uninitialized (_mm512_undefined_pd); not our code.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#if defined(__AVX512F__)
#include <immintrin.h>
#define CAPSIM_FLUID_AVX512 1
#elif defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define CAPSIM_FLUID_AVX2 1
#endif

namespace capsim::fluid::simd {

#if defined(CAPSIM_FLUID_AVX512)
using Vd = __m512d;
constexpr int kW = 8;
inline Vd vload(const double* p) { return _mm512_loadu_pd(p); }
inline Vd vset(double a) { return _mm512_set1_pd(a); }
inline Vd vzero() { return _mm512_setzero_pd(); }
inline Vd vadd(Vd a, Vd b) { return _mm512_add_pd(a, b); }
inline Vd vsub(Vd a, Vd b) { return _mm512_sub_pd(a, b); }
inline Vd vmul(Vd a, Vd b) { return _mm512_mul_pd(a, b); }
inline Vd vfma(Vd a, Vd b, Vd c) { return _mm512_fmadd_pd(a, b, c); }    // a*b + c
inline Vd vfnma(Vd a, Vd b, Vd c) { return _mm512_fnmadd_pd(a, b, c); }  // c − a*b
inline double vsum(Vd a) {                                               // fixed order: (lo + hi) halves, then pairs
  const __m256d h = _mm256_add_pd(_mm512_castpd512_pd256(a), _mm512_extractf64x4_pd(a, 1));
  const __m128d s = _mm_add_pd(_mm256_castpd256_pd128(h), _mm256_extractf128_pd(h, 1));
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}
inline Vd vrsqrt(Vd r2) {
  Vd y = _mm512_rsqrt14_pd(r2);
  const Vd h = vmul(r2, vset(0.5));
  const Vd th = vset(1.5);
  y = vmul(y, vfnma(h, vmul(y, y), th));
  y = vmul(y, vfnma(h, vmul(y, y), th));
  return y;
}
#elif defined(CAPSIM_FLUID_AVX2)
using Vd = __m256d;
constexpr int kW = 4;
inline Vd vload(const double* p) { return _mm256_loadu_pd(p); }
inline Vd vset(double a) { return _mm256_set1_pd(a); }
inline Vd vzero() { return _mm256_setzero_pd(); }
inline Vd vadd(Vd a, Vd b) { return _mm256_add_pd(a, b); }
inline Vd vsub(Vd a, Vd b) { return _mm256_sub_pd(a, b); }
inline Vd vmul(Vd a, Vd b) { return _mm256_mul_pd(a, b); }
inline Vd vfma(Vd a, Vd b, Vd c) { return _mm256_fmadd_pd(a, b, c); }
inline Vd vfnma(Vd a, Vd b, Vd c) { return _mm256_fnmadd_pd(a, b, c); }
inline double vsum(Vd a) {
  const __m128d lo = _mm256_castpd256_pd128(a), hi = _mm256_extractf128_pd(a, 1);
  const __m128d s = _mm_add_pd(lo, hi);
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}
inline Vd vrsqrt(Vd r2) {
  Vd y = _mm256_cvtps_pd(_mm_rsqrt_ps(_mm256_cvtpd_ps(r2)));
  const Vd h = vmul(r2, vset(0.5));
  const Vd th = vset(1.5);
  y = vmul(y, vfnma(h, vmul(y, y), th));
  y = vmul(y, vfnma(h, vmul(y, y), th));
  return y;
}
#endif

#if defined(CAPSIM_FLUID_AVX512)
inline Vd vsqrt(Vd a) { return _mm512_sqrt_pd(a); }
inline void vstore(double* p, Vd a) { _mm512_storeu_pd(p, a); }
#elif defined(CAPSIM_FLUID_AVX2)
inline Vd vsqrt(Vd a) { return _mm256_sqrt_pd(a); }
inline void vstore(double* p, Vd a) { _mm256_storeu_pd(p, a); }
#endif

#if defined(CAPSIM_FLUID_AVX512) || defined(CAPSIM_FLUID_AVX2)
// Single precision, 8 lanes on both instruction sets (AVX-512 machines run the AVX2 forms):
// the far-field levels of the adaptive single layer (stokeslet_batch.hpp).
using Vf = __m256;
constexpr int kWf = 8;
inline Vf fload(const float* p) { return _mm256_loadu_ps(p); }
inline Vf fset(float a) { return _mm256_set1_ps(a); }
inline Vf fzero() { return _mm256_setzero_ps(); }
inline Vf fsub(Vf a, Vf b) { return _mm256_sub_ps(a, b); }
inline Vf fmul(Vf a, Vf b) { return _mm256_mul_ps(a, b); }
inline Vf ffma(Vf a, Vf b, Vf c) { return _mm256_fmadd_ps(a, b, c); }
inline Vf ffnma(Vf a, Vf b, Vf c) { return _mm256_fnmadd_ps(a, b, c); }
/// 1/sqrt: the 12-bit estimate and one Newton step, ~2e-7 relative (float's own 6e-8 beside it).
inline Vf frsqrt(Vf r2) {
  const Vf y = _mm256_rsqrt_ps(r2);
  return fmul(y, ffnma(fmul(fmul(r2, fset(0.5f)), y), y, fset(1.5f)));
}
/// acc + the 8 lanes of a, widened to double (lanes 0-3, then 4-7: a fixed order).
inline Vd vadd_widened(Vd acc, Vf a) {
#if defined(CAPSIM_FLUID_AVX512)
  return _mm512_add_pd(acc, _mm512_cvtps_pd(a));
#else
  const Vd lo = _mm256_cvtps_pd(_mm256_castps256_ps128(a)), hi = _mm256_cvtps_pd(_mm256_extractf128_ps(a, 1));
  return vadd(vadd(acc, lo), hi);
#endif
}
#endif

}  // namespace capsim::fluid::simd
