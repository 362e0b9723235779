// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/config/dmp_config.hpp"

namespace dmpfield {
namespace {

Schema<DmpConfig> make_dmp_schema() {
  using P = DmpParameters;
  const auto p = [](auto member) { return field(&DmpConfig::parameters, member); };
  Schema<DmpConfig> s("dmp");
  s.number("alpha_z", p(&P::alpha_z), "", Range::positive(),
           "spring gain of the transformation system (report 1.2)");
  s.number("beta_z", p(&P::beta_z), "", Range::positive(),
           "damper gain; the default is critical damping")
      .absent("alpha_z / 4", "6.25");
  s.number("alpha_x", p(&P::alpha_x), "", Range::positive(),
           "decay of the canonical system, x(tau) = e^-alpha_x");
  s.integer("n_basis", p(&P::n_basis), "", Range::between(2, kMaxBasisFunctions),
            "number N of Gaussian basis functions (report 1.4–1.6)");
  s.number("time_scale", &DmpConfig::time_scale, "", Range::positive(),
           "tau = time_scale × T, T the demonstration's duration; 2 is twice as slow");
  s.choice("forcing_scaling", p(&P::forcing_scaling),
           {{"none", ForcingScaling::kNone}, {"goal_minus_start", ForcingScaling::kGoalMinusStart}},
           "`none`: the report's f (eq. 1.3); `goal_minus_start`: f scaled by (g − y0)/(g_demo − "
           "y0_demo) per dimension (Ijspeert 2013); position only");
  s.choice("forcing_gate", p(&P::forcing_gate),
           {{"none", ForcingGate::kNone}, {"after_tau", ForcingGate::kAfterTau}},
           "`none`: f acts for all t (the report's); `after_tau`: f untouched for t <= tau, taken "
           "smoothly to 0 over `gate_window` × tau after it");
  s.number("gate_window", p(&P::gate_window), "fraction of tau", Range::positive(),
           "length of the gate's closing (used with `after_tau`)");
  s.choice("regression", p(&P::regression),
           {{"least_squares", Regression::kLeastSquares},
            {"locally_weighted", Regression::kLocallyWeighted}},
           "how the weights are fitted (report 1.8–1.9)");
  s.number("regularization", p(&P::regularization), "", Range::non_negative(),
           "ridge on the normal equations, relative to their largest diagonal entry");
  s.integer("substeps", p(&P::substeps), "", Range::between(1, 1000),
            "semi-implicit Euler sub-steps per rollout step");
  s.number("stall_speed", &DmpConfig::stall_speed, "position/s", Range::positive(),
           "a stall is the mean speed over `stall_time` (displacement / `stall_time`) below "
           "this while the goal distance is above `goal_tolerance` (dmp-rollout's outcome, the "
           "planner's `stalled` state)")
      .absent("2 % of the mean speed, the start–goal distance / tau", "0.05");
  s.number("stall_time", &DmpConfig::stall_time, "s", Range::positive(),
           "how long the mean speed stays below `stall_speed` before a stall is reported")
      .absent("0.1 tau", "0.5");
  s.number("goal_tolerance", &DmpConfig::goal_tolerance, "position", Range::positive(),
           "goal distance at the end within which the outcome is `reached`")
      .absent("1 % of the start–goal distance", "0.01");
  s.validate([](const ConfigNode& section, DmpConfig& c) {
    section.checked([&] { c.parameters.validate(); });
  });
  return s;
}

}  // namespace

const Schema<DmpConfig>& dmp_schema() {
  static const Schema<DmpConfig> schema = make_dmp_schema();
  return schema;
}

DmpConfig parse_dmp(const ConfigNode& section) {
  DmpConfig config;
  dmp_schema().read(section, config);
  return config;
}

}  // namespace dmpfield
