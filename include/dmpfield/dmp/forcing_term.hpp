// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The learned forcing term f(x) of a DMP (report eq. 1.3) and its fit (eq. 1.7-1.9).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "dmpfield/dmp/basis_functions.hpp"
#include "dmpfield/dmp/parameters.hpp"

namespace dmpfield {

/// f(x) = gate(x) * x * sum_i w_i phi_i(x), one column of weights per dimension (eq. 1.3).
/// gate(x) = 1 unless ForcingGate::kAfterTau: then 1 for x >= x(tau) = e^-alpha_x, 0 for
/// x <= e^-alpha_x (1 + gate_window), and a quintic smoothstep in x between (C2 in time).
/// Constant after construction; evaluate() allocates nothing.
class ForcingTerm {
 public:
  /// weights: N x D (N = basis.size()). Throws std::invalid_argument on a size mismatch or
  /// non-finite weight.
  ForcingTerm(const BasisFunctions& basis, const Eigen::MatrixXd& weights, ForcingGate gate,
              double gate_window);

  int dimensions() const { return static_cast<int>(weights_.cols()); }  ///< D
  const BasisFunctions& basis() const { return basis_; }                ///< the N Gaussians
  const Eigen::MatrixXd& weights() const { return weights_; }           ///< w, N x D
  ForcingGate gate_type() const { return gate_; }                       ///< as constructed

  /// The gate factor in [0, 1] at phase x. No allocation.
  double gate(double x) const;

  /// f(x) into f (D values): evaluate(x, f, cell) with a binary search for the cell. No
  /// allocation.
  void evaluate(double x, Eigen::Ref<Eigen::VectorXd> f) const;

  /// f(x) into f for a phase near that of the last call (a rollout's next step): cell holds the
  /// nearest centre found then (any value at first; 0 at a reset) and is updated. Inside the
  /// centres one pass over the fixed window rounded up to a multiple of 4 functions (EQUATIONS.md,
  /// "Windowed basis"): exponents, exponentials, their sum and every dimension's weighted sum,
  /// normalised once; elsewhere the growing window's normalised activations. Bit-identical to
  /// evaluate(x, f), which is this without a hint. No allocation.
  void evaluate(double x, Eigen::Ref<Eigen::VectorXd> f, int& cell) const;

  /// f(x) into f from the activations at x (basis().activations(x, active)) and the gate g =
  /// gate(x), for DMPs whose forcing terms share a basis and a phase. No allocation.
  void evaluate(double x, double g, const BasisFunctions::Active& active,
                Eigen::Ref<Eigen::VectorXd> f) const;

 private:
  BasisFunctions basis_;
  Eigen::MatrixXd weights_;
  ForcingGate gate_;
  double gate_open_;    ///< x(tau)
  double gate_closed_;  ///< x((1 + gate_window) tau)
  // The step's window (evaluate with a cell): P = window_size() rounded up to a multiple of 4
  // (0: none), and N + 3 centres, widths and rows of weights, the 3 after the N-th a function
  // that is 0 (its exponent below kWindowExpFloor) with weights 0, so that a window of P
  // functions that starts at max(0, min(window_start, N - P)) holds every function of the fixed
  // window and never reads past the arrays.
  int padded_window_ = 0;
  int padded_dimensions_ = 0;           ///< D rounded up to a multiple of 4
  std::vector<double> padded_centers_;  ///< N + 3
  std::vector<double> padded_widths_;   ///< N + 3
  std::vector<double> padded_weights_;  ///< (N + 3) x padded_dimensions_, row i: w_i of every d
};

/// Weights W (N x D) with x_j * sum_i W(i, d) phi_i(x_j) ~= F(j, d) for the phases x (T samples)
/// and targets F (T x D): regularised least squares on the normal equations (one solve for every
/// column, eq. 1.8-1.9) or locally weighted regression (one basis function at a time).
/// `regularization` scales a ridge by the largest diagonal entry of Phi^T Phi.
Eigen::MatrixXd fit_forcing_weights(const BasisFunctions& basis, const Eigen::VectorXd& x,
                                    const Eigen::MatrixXd& F, Regression regression,
                                    double regularization);

/// The phases x_j = exp(-alpha_x (t_j - t_0) / T) of a demonstration's sample times t, T its
/// duration (tau = T while learning).
Eigen::VectorXd demonstration_phases(const Eigen::VectorXd& t, double alpha_x);

/// The forcing term of a DMP with these (validated) parameters fitted to the targets F (T x D)
/// at the phases x (eq. 1.8-1.9): basis, regression, gate.
ForcingTerm learn_forcing_term(const DmpParameters& parameters, const Eigen::VectorXd& x,
                               const Eigen::MatrixXd& F);

}  // namespace dmpfield
