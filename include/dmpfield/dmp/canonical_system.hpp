// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The canonical system tau dx/dt = -alpha_x x (report eq. 1.2c as corrected in EQUATIONS.md),
/// shared by every transformation system of a DMP.
#pragma once

#include <cmath>

#include "dmpfield/dmp/parameters.hpp"

namespace dmpfield {

/// Advances the phase x by dt in parameters.substeps sub-steps of h = dt / substeps, calling
/// integrate(x, h) for the transformation systems at the start of each sub-step. The phase is
/// advanced exactly: x <- x exp(-alpha_x h / tau). Returns the new phase. No allocation.
template <class Integrate>
double advance_phase(const DmpParameters& parameters, double x, double dt, double tau,
                     Integrate&& integrate) {
  const double h = dt / parameters.substeps;
  const double decay = std::exp(-parameters.alpha_x * h / tau);
  for (int s = 0; s < parameters.substeps; ++s) {
    integrate(x, h);
    x *= decay;
  }
  return x;
}

/// The phase decay factor exp(-alpha_x h / tau) of advance_phase, remembered for the last (dt,
/// tau): a rollout stepping at a fixed rate computes the exponential once. Same value.
class PhaseDecay {
 public:
  /// The factor for one sub-step of dt / substeps.
  double operator()(const DmpParameters& parameters, double dt, double tau) {
    if (dt != dt_ || tau != tau_) {
      dt_ = dt;
      tau_ = tau;
      decay_ = std::exp(-parameters.alpha_x * (dt / parameters.substeps) / tau);
    }
    return decay_;
  }

 private:
  double dt_ = -1.0;
  double tau_ = -1.0;
  double decay_ = 1.0;
};

/// advance_phase with the decay factor given (from a PhaseDecay). No allocation.
template <class Integrate>
double advance_phase(const DmpParameters& parameters, double x, double dt, double decay,
                     Integrate&& integrate, int /*tag*/) {
  const double h = dt / parameters.substeps;
  for (int s = 0; s < parameters.substeps; ++s) {
    integrate(x, h);
    x *= decay;
  }
  return x;
}

}  // namespace dmpfield
