// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/dmp/basis_functions.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dmpfield {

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
  // std::exp: the C library's exp dispatches to FMA code at run time, faster on this build
  // (SSE2 only) than Eigen's packet exp: tests/bench/peers.py measured the 7-D steps at
  // 1.13-1.17 x 790ad77's with Eigen's, 0.69-0.78 x with std::exp (loaded machine).
  double sum = 0.0;
  for (int j = 0; j < active.count; ++j) {
    active.phi[j] = std::exp(active.phi[j] - largest);
    sum += active.phi[j];
  }
  const double inverse = 1.0 / sum;
  for (int j = 0; j < active.count; ++j) active.phi[j] *= inverse;
}

void BasisFunctions::raw_activations(double x, Active& active) const {
  window_exponents(x, active);
  for (int j = 0; j < active.count; ++j) active.phi[j] = std::exp(active.phi[j]);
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
