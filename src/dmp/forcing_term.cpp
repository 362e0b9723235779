// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/dmp/forcing_term.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace dmpfield {

ForcingTerm::ForcingTerm(const BasisFunctions& basis, const Eigen::MatrixXd& weights,
                         ForcingGate gate, double gate_window)
    : basis_(basis),
      weights_(weights),
      gate_(gate),
      gate_open_(std::exp(-basis.alpha_x())),
      gate_closed_(std::exp(-basis.alpha_x() * (1.0 + gate_window))) {
  if (weights.rows() != basis.size() || weights.cols() < 1) {
    std::ostringstream message;
    message << "forcing weights: " << weights.rows() << " x " << weights.cols()
            << ", expected n_basis = " << basis.size() << " rows and at least one column";
    throw std::invalid_argument(message.str());
  }
  if (!weights.allFinite()) throw std::invalid_argument("forcing weights: not all finite");
  if (!(std::isfinite(gate_window) && gate_window > 0.0)) {
    std::ostringstream message;
    message << "DMP parameter gate_window = " << gate_window << ": expected a finite value > 0";
    throw std::invalid_argument(message.str());
  }
}

double ForcingTerm::gate(double x) const {
  if (gate_ == ForcingGate::kNone || x >= gate_open_) return 1.0;
  if (x <= gate_closed_) return 0.0;
  const double s = (x - gate_closed_) / (gate_open_ - gate_closed_);
  return s * s * s * (s * (6.0 * s - 15.0) + 10.0);
}

void ForcingTerm::evaluate(double x, Eigen::Ref<Eigen::VectorXd> f) const {
  const double g = gate(x);
  if (g == 0.0) {
    f.setZero();
    return;
  }
  BasisFunctions::Active active;
  basis_.activations(x, active);
  const double scale = g * x;
  for (int d = 0; d < weights_.cols(); ++d) {
    double sum = 0.0;
    for (int k = 0; k < active.count; ++k) sum += weights_(active.first + k, d) * active.phi[k];
    f[d] = scale * sum;
  }
}

Eigen::MatrixXd fit_forcing_weights(const BasisFunctions& basis, const Eigen::VectorXd& x,
                                    const Eigen::MatrixXd& F, Regression regression,
                                    double regularization) {
  const int n = basis.size();
  const int dims = static_cast<int>(F.cols());
  if (F.rows() != x.size()) {
    throw std::invalid_argument("forcing fit: phase samples and targets differ in length");
  }
  Eigen::MatrixXd weights = Eigen::MatrixXd::Zero(n, dims);
  if (regression == Regression::kLocallyWeighted) {
    // w_i = sum_j psi_i(x_j) x_j F_j / sum_j psi_i(x_j) x_j^2: the local model f ~ w_i x near c_i.
    Eigen::VectorXd denominator = Eigen::VectorXd::Zero(n);
    for (int j = 0; j < x.size(); ++j) {
      for (int i = 0; i < n; ++i) {
        const double psi = basis.psi(i, x[j]);
        weights.row(i) += psi * x[j] * F.row(j);
        denominator[i] += psi * x[j] * x[j];
      }
    }
    for (int i = 0; i < n; ++i) {
      if (denominator[i] > 0.0) weights.row(i) /= denominator[i];
    }
    return weights;
  }
  // Normal equations (Phi^T Phi + r I) W = Phi^T F, accumulated from the few active basis
  // functions of each sample: Phi is never formed.
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, dims);
  BasisFunctions::Active active;
  for (int j = 0; j < x.size(); ++j) {
    basis.activations(x[j], active);
    for (int a = 0; a < active.count; ++a) {
      const double phi_a = x[j] * active.phi[a];
      rhs.row(active.first + a) += phi_a * F.row(j);
      for (int b = 0; b < active.count; ++b) {
        normal(active.first + a, active.first + b) += phi_a * x[j] * active.phi[b];
      }
    }
  }
  const double ridge = regularization * normal.diagonal().maxCoeff() + 1e-300;
  normal.diagonal().array() += ridge;
  weights = normal.ldlt().solve(rhs);
  return weights;
}

Eigen::VectorXd demonstration_phases(const Eigen::VectorXd& t, double alpha_x) {
  const double T = t[t.size() - 1] - t[0];
  return (-alpha_x / T * (t.array() - t[0])).exp().matrix();
}

ForcingTerm learn_forcing_term(const DmpParameters& parameters, const Eigen::VectorXd& x,
                               const Eigen::MatrixXd& F) {
  const BasisFunctions basis(parameters.n_basis, parameters.alpha_x);
  return ForcingTerm(
      basis, fit_forcing_weights(basis, x, F, parameters.regression, parameters.regularization),
      parameters.forcing_gate, parameters.gate_window);
}

}  // namespace dmpfield
