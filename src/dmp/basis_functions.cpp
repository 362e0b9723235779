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

void BasisFunctions::activations(double x, Active& active) const {
  const int n = size();
  const int k = nearest_center(x);
  double largest = exponent(k, x);
  int first = k;
  int last = k;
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
  active.first = first;
  active.count = last - first + 1;
  double sum = 0.0;
  for (int j = 0; j < active.count; ++j) {
    active.phi[j] = std::exp(exponent(first + j, x) - largest);
    sum += active.phi[j];
  }
  for (int j = 0; j < active.count; ++j) active.phi[j] /= sum;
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
