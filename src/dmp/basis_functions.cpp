// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/dmp/basis_functions.hpp"

#include "dmpfield/dmp/window_exp.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "window_exp_avx2.hpp"

namespace dmpfield {

#if defined(DMPFIELD_WINDOW_EXP_AVX2)
namespace {

using detail::window_exp_four;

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

}  // namespace
#endif

void window_exp(double* v, int count) {
#if defined(DMPFIELD_WINDOW_EXP_AVX2)
  if (detail::window_exp_avx2_fma()) {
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

  // The cells' boundaries: boundaries_[k] is the phase between c_k and c_{k+1} where their
  // exponents are equal, so that k is the nearest centre of x for boundaries_[k] <= x <=
  // boundaries_[k - 1].
  const auto boundary = [&](int a, int b) {
    const double sa = std::sqrt(widths_[a]), sb = std::sqrt(widths_[b]);
    return (sa * centers_[a] + sb * centers_[b]) / (sa + sb);
  };
  boundaries_.resize(n_basis - 1);
  for (int k = 0; k + 1 < n_basis; ++k) boundaries_[k] = boundary(k, k + 1);
  // The fixed window's radius R: the farthest reach of the growing window (the rule outside the
  // centres) over 33 phases per cell, from the cell's lower to its upper bound, plus one. The
  // exponents fall monotonically away from the nearest centre, so the growing window at x reaches
  // beyond the radius found so far exactly when a function at that radius + 1 on either side is
  // within the cutoff of the largest exponent: one or two exponents a phase instead of the walk.
  int reach = 0;
  for (int k = 0; k < n_basis; ++k) {
    const double upper = k == 0 ? centers_[0] : boundaries_[k - 1];
    const double lower = k == n_basis - 1 ? centers_[k] : boundaries_[k];
    for (int s = 0; s <= 32; ++s) {
      const double x = lower + (upper - lower) * s / 32.0;
      double largest = exponent(k, x);
      if (k > 0) largest = std::max(largest, exponent(k - 1, x));
      if (k + 1 < n_basis) largest = std::max(largest, exponent(k + 1, x));
      const double threshold = largest - kExponentCutoff;
      while (2 * (reach + 1) + 1 <= kMaxActive) {
        const int left = k - (reach + 1), right = k + reach + 1;
        if (!(left >= 0 && exponent(left, x) >= threshold) &&
            !(right < n_basis && exponent(right, x) >= threshold)) {
          break;
        }
        ++reach;
      }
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

int BasisFunctions::nearest_center(double x, int hint) const {
  // k is the number of boundaries above x: boundaries_[k] <= x < boundaries_[k - 1]. The same k
  // from the hint (a few cells' walk, for a phase that moves little between calls) and from the
  // binary search, so that the window is a function of x alone.
  const int n = size();
  if (hint >= 0 && hint < n) {
    int k = hint;
    for (int moves = 0; moves < 4; ++moves) {
      if (k + 1 < n && x < boundaries_[k]) {
        ++k;
      } else if (k > 0 && x >= boundaries_[k - 1]) {
        --k;
      } else {
        return k;
      }
    }
  }
  return nearest_center(x);
}

int BasisFunctions::nearest_center(double x) const {
  // The exponents of c_k and c_{k+1} are equal at boundaries_[k]: x above it is nearer c_k.
  const double* begin = boundaries_.data();
  const double* end = begin + boundaries_.size();
  return static_cast<int>(std::partition_point(begin, end, [x](double b) { return b > x; }) -
                          begin);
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
