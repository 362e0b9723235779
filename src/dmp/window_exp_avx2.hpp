// SPDX-License-Identifier: BSD-3-Clause
// Private to src/dmp: window_exp_one (include/dmpfield/dmp/window_exp.hpp) four at a time with
// AVX2 + FMA, for the translation units that evaluate windows of basis functions (the basis, the
// forcing term's step and fit). DMPFIELD_WINDOW_EXP_AVX2 is defined where it is compiled; the
// callers check window_exp_avx2_fma() (the CPU's, once) before calling it.
#pragma once

#include "dmpfield/dmp/window_exp.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define DMPFIELD_WINDOW_EXP_AVX2 1
#endif

namespace dmpfield::detail {

#if defined(DMPFIELD_WINDOW_EXP_AVX2)
// window_exp_one four at a time, with the multiply-adds fused: compiled for AVX2 + FMA whatever
// the build's flags, called only where the CPU has both.
__attribute__((target("avx2,fma"))) inline __m256d window_exp_four(__m256d y) {
  const __m256d floor = _mm256_set1_pd(kWindowExpFloor);
  const __m256d log2e = _mm256_set1_pd(1.4426950408889634);
  const __m256d minus_ln2_hi = _mm256_set1_pd(-6.93147180369123816490e-01);
  const __m256d minus_ln2_lo = _mm256_set1_pd(-1.90821492927058770002e-10);
  const __m256d shift = _mm256_set1_pd(6755399441055744.0);
  y = _mm256_max_pd(y, floor);
  const __m256d shifted = _mm256_fmadd_pd(y, log2e, shift);
  const __m256d n = _mm256_sub_pd(shifted, shift);
  const __m256d r = _mm256_fmadd_pd(n, minus_ln2_lo, _mm256_fmadd_pd(n, minus_ln2_hi, y));
  // sum_{i <= 13} r^i / i! by Estrin's scheme (pairs, then pairs of pairs): 5 multiply-adds deep
  // instead of Horner's 13, so the four lanes' chains finish sooner.
  const __m256d r2 = _mm256_mul_pd(r, r);
  const __m256d r4 = _mm256_mul_pd(r2, r2);
  const __m256d r8 = _mm256_mul_pd(r4, r4);
  const __m256d p01 = _mm256_add_pd(r, _mm256_set1_pd(1.0));
  const __m256d p23 = _mm256_fmadd_pd(r, _mm256_set1_pd(1.0 / 6.0), _mm256_set1_pd(0.5));
  const __m256d p45 = _mm256_fmadd_pd(r, _mm256_set1_pd(1.0 / 120.0), _mm256_set1_pd(1.0 / 24.0));
  const __m256d p67 = _mm256_fmadd_pd(r, _mm256_set1_pd(1.0 / 5040.0), _mm256_set1_pd(1.0 / 720.0));
  const __m256d p89 =
      _mm256_fmadd_pd(r, _mm256_set1_pd(1.0 / 362880.0), _mm256_set1_pd(1.0 / 40320.0));
  const __m256d p1011 =
      _mm256_fmadd_pd(r, _mm256_set1_pd(1.0 / 39916800.0), _mm256_set1_pd(1.0 / 3628800.0));
  const __m256d p1213 =
      _mm256_fmadd_pd(r, _mm256_set1_pd(1.0 / 6227020800.0), _mm256_set1_pd(1.0 / 479001600.0));
  const __m256d p03 = _mm256_fmadd_pd(r2, p23, p01);
  const __m256d p47 = _mm256_fmadd_pd(r2, p67, p45);
  const __m256d p811 = _mm256_fmadd_pd(r2, p1011, p89);
  const __m256d p07 = _mm256_fmadd_pd(r4, p47, p03);
  const __m256d p813 = _mm256_fmadd_pd(r4, p1213, p811);
  const __m256d p = _mm256_fmadd_pd(r8, p813, p07);
  return _mm256_castsi256_pd(_mm256_add_epi64(_mm256_castpd_si256(p),
                                              _mm256_slli_epi64(_mm256_castpd_si256(shifted), 52)));
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12: _mm512_undefined_pd()
#endif
// window_exp_four eight at a time (AVX-512F), the same operations lane by lane.
__attribute__((target("avx512f"))) inline __m512d window_exp_eight(__m512d y) {
  const __m512d floor = _mm512_set1_pd(kWindowExpFloor);
  const __m512d log2e = _mm512_set1_pd(1.4426950408889634);
  const __m512d minus_ln2_hi = _mm512_set1_pd(-6.93147180369123816490e-01);
  const __m512d minus_ln2_lo = _mm512_set1_pd(-1.90821492927058770002e-10);
  const __m512d shift = _mm512_set1_pd(6755399441055744.0);
  y = _mm512_max_pd(y, floor);
  const __m512d shifted = _mm512_fmadd_pd(y, log2e, shift);
  const __m512d n = _mm512_sub_pd(shifted, shift);
  const __m512d r = _mm512_fmadd_pd(n, minus_ln2_lo, _mm512_fmadd_pd(n, minus_ln2_hi, y));
  // sum_{i <= 13} r^i / i! by Estrin's scheme (pairs, then pairs of pairs): 5 multiply-adds deep
  // instead of Horner's 13, so the eight lanes' chains finish sooner.
  const __m512d r2 = _mm512_mul_pd(r, r);
  const __m512d r4 = _mm512_mul_pd(r2, r2);
  const __m512d r8 = _mm512_mul_pd(r4, r4);
  const __m512d p01 = _mm512_add_pd(r, _mm512_set1_pd(1.0));
  const __m512d p23 = _mm512_fmadd_pd(r, _mm512_set1_pd(1.0 / 6.0), _mm512_set1_pd(0.5));
  const __m512d p45 = _mm512_fmadd_pd(r, _mm512_set1_pd(1.0 / 120.0), _mm512_set1_pd(1.0 / 24.0));
  const __m512d p67 = _mm512_fmadd_pd(r, _mm512_set1_pd(1.0 / 5040.0), _mm512_set1_pd(1.0 / 720.0));
  const __m512d p89 =
      _mm512_fmadd_pd(r, _mm512_set1_pd(1.0 / 362880.0), _mm512_set1_pd(1.0 / 40320.0));
  const __m512d p1011 =
      _mm512_fmadd_pd(r, _mm512_set1_pd(1.0 / 39916800.0), _mm512_set1_pd(1.0 / 3628800.0));
  const __m512d p1213 =
      _mm512_fmadd_pd(r, _mm512_set1_pd(1.0 / 6227020800.0), _mm512_set1_pd(1.0 / 479001600.0));
  const __m512d p03 = _mm512_fmadd_pd(r2, p23, p01);
  const __m512d p47 = _mm512_fmadd_pd(r2, p67, p45);
  const __m512d p811 = _mm512_fmadd_pd(r2, p1011, p89);
  const __m512d p07 = _mm512_fmadd_pd(r4, p47, p03);
  const __m512d p813 = _mm512_fmadd_pd(r4, p1213, p811);
  const __m512d p = _mm512_fmadd_pd(r8, p813, p07);
  return _mm512_castsi512_pd(_mm512_add_epi64(_mm512_castpd_si512(p),
                                              _mm512_slli_epi64(_mm512_castpd_si512(shifted), 52)));
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

/// True where the CPU has AVX2 and FMA (the cpuid bits, read once). DMPFIELD_NO_AVX2 at compile
/// time: false.
inline bool window_exp_avx2_fma() {
#if defined(DMPFIELD_NO_AVX2)  // to test the scalar paths on a CPU with AVX2
  return false;
#endif
  static const bool kHas = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return kHas;
}
/// True where the CPU has AVX-512F as well (the cpuid bits, read once). DMPFIELD_NO_AVX512 at
/// compile time: false (to test the AVX2 paths on such a CPU).
inline bool window_exp_avx512() {
#if defined(DMPFIELD_NO_AVX512)
  return false;
#else
  static const bool kHas = [] {
    __builtin_cpu_init();
    return window_exp_avx2_fma() && __builtin_cpu_supports("avx512f");
  }();
  return kHas;
#endif
}
#else
inline bool window_exp_avx2_fma() { return false; }
inline bool window_exp_avx512() { return false; }
#endif

}  // namespace dmpfield::detail
