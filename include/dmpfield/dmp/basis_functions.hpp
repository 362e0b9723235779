// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Gaussian basis functions on the phase x (report eq. 1.4-1.6).
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

namespace dmpfield {

/// psi_i(x) = exp(-h_i (x - c_i)^2), i = 1..N, with
///   c_i = exp(-alpha_x (i - 1) / (N - 1))    (eq. 1.5: evenly spaced in time for tau = T)
///   h_i = 1 / (c_{i+1} - c_i)^2, h_N = h_{N-1}   (eq. 1.6)
/// and the normalised activations phi_i(x) = psi_i(x) / sum_k psi_k(x) used by eq. 1.3.
/// The normalisation subtracts the largest exponent before exponentiating, so it stays 0/0-free
/// where every psi_i underflows (x below the last centre, t > tau).
class BasisFunctions {
 public:
  /// Most activations that are not negligible at one phase; the widths make about 14 of them
  /// exceed 1e-17 of the largest, so this bound is never reached in practice.
  static constexpr int kMaxActive = 64;
  /// Exponents this far below the largest (e^-40 = 4e-18) are dropped: below double precision.
  static constexpr double kExponentCutoff = 40.0;

  /// The activations that matter at one phase: phi_{first+k} = phi[k] for k < count; every other
  /// phi_i is below 4e-18 of the largest and taken as 0. Fixed storage: computing it allocates
  /// nothing.
  struct Active {
    int first = 0;                         ///< index of the first activation held
    int count = 0;                         ///< how many are held, 1..kMaxActive
    std::array<double, kMaxActive> phi{};  ///< phi_{first+k} for k < count, summing to 1
  };

  /// Throws std::invalid_argument when n_basis < 2 or alpha_x is not finite and > 0.
  BasisFunctions(int n_basis, double alpha_x);

  int size() const { return static_cast<int>(centers_.size()); }  ///< N
  double alpha_x() const { return alpha_x_; }                     ///< as constructed
  const Eigen::VectorXd& centers() const { return centers_; }     ///< c_i, decreasing from 1
  const Eigen::VectorXd& widths() const { return widths_; }       ///< h_i

  /// Unnormalised psi_i(x) (eq. 1.4); i is 0-based here. Precondition: 0 <= i < size().
  double psi(int i, double x) const;

  /// Normalised activations at x, windowed around the nearest centre. No allocation.
  /// Inside the centres (c_N <= x <= c_1) the window is fixed: the window_size() functions
  /// starting at window_first(k) for the nearest centre k, a superset of every function within
  /// kExponentCutoff of the largest exponent anywhere in k's cell (EQUATIONS.md, "Windowed
  /// basis"), in one branch-free loop. Outside (t > tau) the window grows
  /// from the nearest centre until the next exponent is negligible (up to kMaxActive).
  void activations(double x, Active& active) const;

  /// The unnormalised psi_i(x) of the same window as activations(x, active), into active.phi
  /// (not summing to 1). Used by locally weighted regression. No allocation.
  void raw_activations(double x, Active& active) const;

  /// Functions held by activations() inside the centres: 2 (R + 1) + 1 (or N when smaller); 0
  /// when that would exceed kMaxActive (then every phase uses the growing window).
  int window_size() const { return window_size_; }

  /// The first function of the fixed window at x (activations() holds window_size() functions
  /// from there), or -1 where x is outside the centres and the window grows instead.
  int window_start(double x) const {
    if (window_size_ == 0 || !(x >= centers_[size() - 1] && x <= centers_[0])) return -1;
    return window_first_[nearest_center(x)];
  }

  /// window_start(x) for a phase near that of the last call: cell holds the nearest centre found
  /// then (any value at first) and is updated; a few cells from it are walked before a binary
  /// search. Same window as window_start(x) (up to a tie at a cell's boundary). No allocation.
  int window_start(double x, int& cell) const {
    if (window_size_ == 0 || !(x >= centers_[size() - 1] && x <= centers_[0])) return -1;
    cell = nearest_center(x, cell);
    return window_first_[cell];
  }

  /// The nearest centre's index k at x (the largest exponent; 0 above c_1, N - 1 below c_N),
  /// walked from hint (a few cells, then a binary search; none for a hint outside 0..N-1), the
  /// same k whatever the hint. No allocation.
  int nearest_center(double x, int hint) const;

  /// All N normalised activations at x into phi (size N). No allocation.
  void activations(double x, Eigen::Ref<Eigen::VectorXd> phi) const;

 private:
  double exponent(int i, double x) const;
  int nearest_center(double x) const;
  /// The growing window of the region outside the centres (and the reference for R).
  void grow_window(double x, int k, int& first, int& last, double& largest) const;
  /// first index and exponents of the fixed window at x (inside the centres); returns the
  /// largest exponent's value to subtract.
  double window_exponents(double x, Active& active) const;

  double alpha_x_;
  Eigen::VectorXd centers_;
  Eigen::VectorXd widths_;
  int window_size_ = 0;             ///< W = min(N, 2 R + 1)
  std::vector<int> window_first_;   ///< per nearest centre k: clamp(k - R, 0, N - W)
  std::vector<double> boundaries_;  ///< N - 1 phases between neighbouring centres' cells
};

}  // namespace dmpfield
