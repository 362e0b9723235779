// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/dmp/basis_functions.hpp"

#include "dmpfield/dmp/window_exp.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define DMPFIELD_WINDOW_EXP_AVX2 1
#endif

namespace dmpfield {

#if defined(DMPFIELD_WINDOW_EXP_AVX2)
namespace {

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

__attribute__((target("avx2,fma"))) void window_exp_avx2(double* v, int count) {
  int k = 0;
  for (; k + 4 <= count; k += 4) _mm256_storeu_pd(v + k, window_exp_four(_mm256_loadu_pd(v + k)));
  if (k < count) {
    // The last 1-3 values through one padded vector (the padding's exp(0) is discarded).
    alignas(32) double tail[4] = {0.0, 0.0, 0.0, 0.0};
    for (int j = k; j < count; ++j) tail[j - k] = v[j];
    _mm256_store_pd(tail, window_exp_four(_mm256_load_pd(tail)));
    for (int j = k; j < count; ++j) v[j] = tail[j - k];
  }
}

bool cpu_has_avx2_fma() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

const bool kAvx2Fma = cpu_has_avx2_fma();

}  // namespace
#endif

void window_exp(double* v, int count) {
#if defined(DMPFIELD_WINDOW_EXP_AVX2)
  if (kAvx2Fma) {
    window_exp_avx2(v, count);
    return;
  }
#endif
  for (int k = 0; k < count; ++k) v[k] = detail::window_exp_one(v[k]);
}

BasisFunctions::BasisFunctions(int n_basis, double alpha_x) : alpha_x_(alpha_x) {
  if (n_basis < 2) {
    std::ostringstream message;
    message << "DMP parameter n_basis = " << n_basis << ": expected an integer >= 2";
    throw std::invalid_argument(message.str());
  }
  if (!(std::isfinite(alpha_x) && alpha_x > 0.0)) {
    std::ostringstream message;
    message << "DMP parameter alpha_x = " << alpha_x << ": expected a finite value > 0";
    throw std::invalid_argument(message.str());
  }
  centers_.resize(n_basis);
  widths_.resize(n_basis);
  for (int i = 0; i < n_basis; ++i) {
    centers_[i] = std::exp(-alpha_x * i / (n_basis - 1.0));
  }
  for (int i = 0; i + 1 < n_basis; ++i) {
    const double spacing = centers_[i + 1] - centers_[i];
    widths_[i] = 1.0 / (spacing * spacing);
  }
  widths_[n_basis - 1] = widths_[n_basis - 2];

  // The fixed window's radius R: the farthest reach of the growing window (the rule outside the
  // centres) over 33 phases per cell, from the cell's lower to its upper bound, plus one.
  const auto boundary = [&](int a, int b) {
    const double sa = std::sqrt(widths_[a]), sb = std::sqrt(widths_[b]);
    return (sa * centers_[a] + sb * centers_[b]) / (sa + sb);
  };
  int reach = 0;
  for (int k = 0; k < n_basis; ++k) {
    const double upper = k == 0 ? centers_[0] : boundary(k - 1, k);
    const double lower = k == n_basis - 1 ? centers_[k] : boundary(k, k + 1);
    for (int s = 0; s <= 32; ++s) {
      const double x = lower + (upper - lower) * s / 32.0;
      int first = 0, last = 0;
      double largest = 0.0;
      grow_window(x, k, first, last, largest);
      reach = std::max({reach, k - first, last - k});
    }
  }
  const int window = std::min(n_basis, 2 * (reach + 1) + 1);
  if (window <= kMaxActive) {
    window_size_ = window;
    window_first_.resize(n_basis);
    for (int k = 0; k < n_basis; ++k) {
      window_first_[k] = std::min(std::max(k - (reach + 1), 0), n_basis - window);
    }
  }
}

double BasisFunctions::exponent(int i, double x) const {
  const double d = x - centers_[i];
  return -widths_[i] * d * d;
}

double BasisFunctions::psi(int i, double x) const { return std::exp(exponent(i, x)); }

int BasisFunctions::nearest_center(double x) const {
  const int n = size();
  // Centres decrease: the first index whose centre is below x bounds x from below.
  const double* begin = centers_.data();
  const int below =
      static_cast<int>(std::upper_bound(begin, begin + n, x, std::greater<double>()) - begin);
  if (below == 0) return 0;
  if (below == n) return n - 1;
  return exponent(below, x) > exponent(below - 1, x) ? below : below - 1;
}

void BasisFunctions::grow_window(double x, int k, int& first, int& last, double& largest) const {
  const int n = size();
  largest = exponent(k, x);
  first = k;
  last = k;
  // Exponents fall monotonically away from the nearest centre, so stop at the first negligible one.
  while (first > 0 && last - first + 1 < kMaxActive) {
    const double e = exponent(first - 1, x);
    if (e < largest - kExponentCutoff) break;
    largest = std::max(largest, e);
    --first;
  }
  while (last + 1 < n && last - first + 1 < kMaxActive) {
    const double e = exponent(last + 1, x);
    if (e < largest - kExponentCutoff) break;
    largest = std::max(largest, e);
    ++last;
  }
}

double BasisFunctions::window_exponents(double x, Active& active) const {
  const int k = nearest_center(x);
  if (window_size_ > 0 && x >= centers_[size() - 1] && x <= centers_[0]) {
    const int first = window_first_[k];
    const double* c = centers_.data() + first;
    const double* h = widths_.data() + first;
    for (int j = 0; j < window_size_; ++j) {
      const double d = x - c[j];
      active.phi[j] = -h[j] * d * d;
    }
    active.first = first;
    active.count = window_size_;
    return active.phi[k - first];
  }
  int first = 0, last = 0;
  double largest = 0.0;
  grow_window(x, k, first, last, largest);
  active.first = first;
  active.count = last - first + 1;
  for (int j = 0; j < active.count; ++j) active.phi[j] = exponent(first + j, x);
  return largest;
}

void BasisFunctions::activations(double x, Active& active) const {
  const double largest = window_exponents(x, active);
  double* phi = active.phi.data();
  for (int j = 0; j < active.count; ++j) phi[j] -= largest;
  window_exp(phi, active.count);
  double sum = 0.0;
  for (int j = 0; j < active.count; ++j) sum += phi[j];
  const double inverse = 1.0 / sum;
  for (int j = 0; j < active.count; ++j) active.phi[j] *= inverse;
}

void BasisFunctions::raw_activations(double x, Active& active) const {
  window_exponents(x, active);
  window_exp(active.phi.data(), active.count);
}

void BasisFunctions::activations(double x, Eigen::Ref<Eigen::VectorXd> phi) const {
  double largest = -INFINITY;
  for (int i = 0; i < size(); ++i) {
    phi[i] = exponent(i, x);
    largest = std::max(largest, phi[i]);
  }
  double sum = 0.0;
  for (int i = 0; i < size(); ++i) {
    phi[i] = std::exp(phi[i] - largest);
    sum += phi[i];
  }
  phi /= sum;
}

}  // namespace dmpfield
