// SPDX-License-Identifier: BSD-3-Clause
// The discrete DMP's step as it was written before the windowed basis (issue #22): every one of
// the N activations (BasisFunctions::activations(x, phi)), the gate, the decay
// exp(-alpha_x h / tau) recomputed every sub-step, and the semi-implicit Euler sub-step of
// EQUATIONS.md. The reference of tests/dmp/rollout_reference_test.cpp, and the "before" line of
// the step in dmp-bench --sweep.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "dmpfield/dmp/discrete_dmp.hpp"

namespace dmpfield::test {

class DenseReferenceRollout {
 public:
  /// From the demonstration's start and start velocity, phase 1, towards its goal.
  explicit DenseReferenceRollout(const DiscreteDmp& dmp)
      : dmp_(dmp),
        goal_(dmp.demo_goal()),
        phi_(dmp.parameters().n_basis),
        f_(dmp.dimensions()),
        none_(Eigen::VectorXd::Zero(dmp.dimensions())) {
    reset();
  }
  void reset() {
    y_ = dmp_.demo_start();
    z_ = dmp_.demo_duration() * dmp_.demo_start_velocity();
    x_ = 1.0;
    time_ = 0.0;
  }
  /// One step of dt with the coupling term C (dimensions() entries).
  void step(double dt, const Eigen::VectorXd& C) {
    const DmpParameters& p = dmp_.parameters();
    const double tau = dmp_.demo_duration();
    const double h = dt / p.substeps;
    const double decay = std::exp(-p.alpha_x * h / tau);
    for (int s = 0; s < p.substeps; ++s) {
      forcing(x_);
      for (int d = 0; d < y_.size(); ++d) {
        const double dz =
            (p.alpha_z * (p.beta() * (goal_[d] - y_[d]) - z_[d]) + f_[d] + C[d]) / tau;
        z_[d] += h * dz;
        y_[d] += h * z_[d] / tau;
      }
      x_ *= decay;
    }
    time_ += dt;
  }
  void step(double dt) { step(dt, none_); }
  const Eigen::VectorXd& position() const { return y_; }
  double time() const { return time_; }

 private:
  // f(x) from all N activations.
  void forcing(double x) {
    const ForcingTerm& forcing = dmp_.forcing();
    const double g = forcing.gate(x);
    if (g == 0.0) {
      f_.setZero();
      return;
    }
    forcing.basis().activations(x, phi_);
    f_ = g * x * (forcing.weights().transpose() * phi_);
  }

  const DiscreteDmp& dmp_;
  Eigen::VectorXd goal_, y_, z_, phi_, f_, none_;
  double x_ = 1.0;
  double time_ = 0.0;
};

}  // namespace dmpfield::test
