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

}  // namespace dmpfield
