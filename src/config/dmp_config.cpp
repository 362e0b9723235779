#include "dmpfield/config/dmp_config.hpp"

namespace dmpfield {

DmpConfig parse_dmp(const ConfigNode& section) {
  DmpConfig config;
  if (!section.defined()) return config;
  section.reject_unknown_keys({"alpha_z", "beta_z", "alpha_x", "n_basis", "time_scale",
                               "forcing_scaling", "forcing_gate", "gate_window", "regression",
                               "regularization", "substeps"});
  DmpParameters& p = config.parameters;
  p.alpha_z = section.number("alpha_z", p.alpha_z, Range::positive());
  p.beta_z = section.number("beta_z", p.beta_z, Range::positive());
  p.alpha_x = section.number("alpha_x", p.alpha_x, Range::positive());
  p.n_basis = section.integer("n_basis", p.n_basis, Range::between(2, kMaxBasisFunctions));
  p.forcing_scaling = section.choice(
      "forcing_scaling", p.forcing_scaling,
      {{"none", ForcingScaling::kNone}, {"goal_minus_start", ForcingScaling::kGoalMinusStart}});
  p.forcing_gate =
      section.choice("forcing_gate", p.forcing_gate,
                     {{"none", ForcingGate::kNone}, {"after_tau", ForcingGate::kAfterTau}});
  p.gate_window = section.number("gate_window", p.gate_window, Range::positive());
  p.regression = section.choice("regression", p.regression,
                                {{"least_squares", Regression::kLeastSquares},
                                 {"locally_weighted", Regression::kLocallyWeighted}});
  p.regularization = section.number("regularization", p.regularization, Range::non_negative());
  p.substeps = section.integer("substeps", p.substeps, Range::between(1, 1000));
  config.time_scale = section.number("time_scale", config.time_scale, Range::positive());
  section.checked([&] { p.validate(); });
  return config;
}

}  // namespace dmpfield
