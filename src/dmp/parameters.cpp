// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/dmp/parameters.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace dmpfield {
namespace {

[[noreturn]] void reject(const char* name, double value, const char* expected) {
  std::ostringstream message;
  message << "DMP parameter " << name << " = " << value << ": expected " << expected;
  throw std::invalid_argument(message.str());
}

}  // namespace

double DmpParameters::beta() const { return std::isnan(beta_z) ? alpha_z / 4.0 : beta_z; }

void DmpParameters::validate() const {
  if (!(std::isfinite(alpha_z) && alpha_z > 0.0)) reject("alpha_z", alpha_z, "a finite value > 0");
  if (!std::isnan(beta_z) && !(std::isfinite(beta_z) && beta_z > 0.0)) {
    reject("beta_z", beta_z, "a finite value > 0 (or unset for alpha_z / 4)");
  }
  if (!(std::isfinite(alpha_x) && alpha_x > 0.0)) reject("alpha_x", alpha_x, "a finite value > 0");
  if (n_basis < 2 || n_basis > kMaxBasisFunctions) {
    const std::string expected = "an integer in [2, " + std::to_string(kMaxBasisFunctions) + "]";
    reject("n_basis", n_basis, expected.c_str());
  }
  if (!(std::isfinite(gate_window) && gate_window > 0.0)) {
    reject("gate_window", gate_window, "a finite value > 0 (fraction of tau)");
  }
  if (!(std::isfinite(regularization) && regularization >= 0.0)) {
    reject("regularization", regularization, "a finite value >= 0");
  }
  if (substeps < 1) reject("substeps", substeps, "an integer >= 1");
}

const char* to_string(ForcingScaling scaling) {
  return scaling == ForcingScaling::kNone ? "none" : "goal_minus_start";
}

const char* to_string(ForcingGate gate) {
  return gate == ForcingGate::kNone ? "none" : "after_tau";
}

const char* to_string(Regression regression) {
  return regression == Regression::kLeastSquares ? "least_squares" : "locally_weighted";
}

}  // namespace dmpfield
