// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Parameters shared by every DMP of the library (discrete, quaternion, 6-DOF).
/// Equations: include/dmpfield/EQUATIONS.md (report 1.2-1.9, 2.4-2.7 as fixed by the project).
#pragma once

#include <limits>
#include <string>

namespace dmpfield {

/// Amplitude factor on the forcing term f (EQUATIONS.md, "Basis functions and forcing term").
enum class ForcingScaling {
  kNone,            ///< the report's eq. 1.3: no factor
  kGoalMinusStart,  ///< Ijspeert 2013: f scaled by (g - y0) / (g_demo - y0_demo) per dimension
};

/// Gate on the forcing term after t = tau (EQUATIONS.md, "Forcing gate").
enum class ForcingGate {
  kNone,      ///< the report's formulation: f(x) acts for all t
  kAfterTau,  ///< f untouched for t <= tau, taken smoothly to 0 over gate_window * tau after it
};

/// How the weights are fitted to the target forcing term (report 1.8-1.9).
enum class Regression {
  kLeastSquares,     ///< one regularised least-squares solve of Phi w = F for all dimensions
  kLocallyWeighted,  ///< locally weighted regression, one basis function at a time
};

/// The most Gaussian basis functions a DMP may have: learning solves an N x N system (8 MB at
/// 1000).
inline constexpr int kMaxBasisFunctions = 1000;

/// The parameters of a DMP (config/README.md, `dmp`); plain values, checked by validate().
struct DmpParameters {
  double alpha_z = 25.0;  ///< spring gain (1/s scaled by tau)
  double beta_z =
      std::numeric_limits<double>::quiet_NaN();  ///< NaN: alpha_z / 4 (critical damping)
  double alpha_x = 1.0;                          ///< canonical decay, x(tau) = e^-alpha_x
  int n_basis = 50;                              ///< N in [2, kMaxBasisFunctions] Gaussians
  ForcingScaling forcing_scaling = ForcingScaling::kNone;  ///< amplitude factor on f
  ForcingGate forcing_gate = ForcingGate::kNone;           ///< gate on f after tau
  double gate_window = 0.005;  ///< fraction of tau over which the gate closes, > 0
  Regression regression = Regression::kLeastSquares;  ///< how the weights are fitted
  double regularization =
      1e-9;          ///< ridge on the normal equations, relative to their largest diagonal
  int substeps = 1;  ///< integration sub-steps per step(dt), >= 1

  /// beta_z as used: the configured value, or alpha_z / 4 when not set.
  double beta() const;

  /// Throws std::invalid_argument naming the first bad parameter, its value and the valid range.
  void validate() const;
};

/// "none" or "goal_minus_start": the configuration's name (static text).
const char* to_string(ForcingScaling scaling);
/// "none" or "after_tau" (static text).
const char* to_string(ForcingGate gate);
/// "least_squares" or "locally_weighted" (static text).
const char* to_string(Regression regression);

}  // namespace dmpfield
