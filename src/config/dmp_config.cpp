// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/config/dmp_config.hpp"

#include "dmpfield/config/demo_config.hpp"

namespace dmpfield {
namespace {

static_assert(decltype(RhythmicKeys::anchor)::MaxRowsAtCompileTime == kMaxDemoDimensions);

Schema<DmpConfig> make_dmp_schema() {
  using P = DmpParameters;
  const auto p = [](auto member) { return field(&DmpConfig::parameters, member); };
  const auto r = [](auto member) { return field(&DmpConfig::rhythmic, member); };
  Schema<DmpConfig> s("dmp");
  s.choice(
      "type", &DmpConfig::type,
      {{"discrete", DmpType::kDiscrete}, {"rhythmic", DmpType::kRhythmic}},
      "`discrete`: a motion to a goal (report 1.2); `rhythmic`: a periodic motion around an "
      "anchor, von Mises basis on a periodic phase (Ijspeert 2013; position only; dmp-rollout, "
      "the Python module and dmp-planner in `pose` (orientation held) or `position` mode)");
  s.number("alpha_z", p(&P::alpha_z), "", Range::positive(),
           "spring gain of the transformation system (report 1.2)");
  s.number("beta_z", p(&P::beta_z), "", Range::positive(),
           "damper gain; the default is critical damping")
      .absent("alpha_z / 4", "6.25");
  s.number("alpha_x", p(&P::alpha_x), "", Range::positive(),
           "decay of the canonical system, x(tau) = e^-alpha_x")
      .when("type", "discrete");
  s.integer("n_basis", p(&P::n_basis), "", Range::between(2, kMaxBasisFunctions),
            "number N of basis functions: Gaussians on x (report 1.4–1.6), von Mises on phi "
            "(rhythmic)");
  s.number("time_scale", &DmpConfig::time_scale, "", Range::positive(),
           "tau = time_scale × T, T the demonstration's duration (rhythmic: its period / 2 pi); 2 "
           "is twice as slow");
  s.choice("forcing_scaling", p(&P::forcing_scaling),
           {{"none", ForcingScaling::kNone}, {"goal_minus_start", ForcingScaling::kGoalMinusStart}},
           "`none`: the report's f (eq. 1.3); `goal_minus_start`: f scaled by (g − y0)/(g_demo − "
           "y0_demo) per dimension (Ijspeert 2013); position only")
      .when("type", "discrete");
  s.choice("forcing_gate", p(&P::forcing_gate),
           {{"none", ForcingGate::kNone}, {"after_tau", ForcingGate::kAfterTau}},
           "`none`: f acts for all t (the report's); `after_tau`: f untouched for t <= tau, taken "
           "smoothly to 0 over `gate_window` × tau after it")
      .when("type", "discrete");
  s.number("gate_window", p(&P::gate_window), "fraction of tau", Range::positive(),
           "length of the gate's closing (used with `after_tau`)")
      .when("type", "discrete");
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
      .absent("2 % of the mean speed, the start–goal distance / tau", "0.05")
      .when("type", "discrete");
  s.number("stall_time", &DmpConfig::stall_time, "s", Range::positive(),
           "how long the mean speed stays below `stall_speed` before a stall is reported")
      .absent("0.1 tau", "0.5")
      .when("type", "discrete");
  s.number("goal_tolerance", &DmpConfig::goal_tolerance, "position", Range::positive(),
           "goal distance at the end within which the outcome is `reached`")
      .absent("1 % of the start–goal distance", "0.01")
      .when("type", "discrete");
  // type: rhythmic (include/dmpfield/dmp/rhythmic_dmp.hpp, EQUATIONS.md "Rhythmic DMPs").
  s.number("period", r(&RhythmicKeys::period), "s", Range::positive(),
           "the demonstration's period; learning uses its whole periods")
      .absent("estimated from the demonstration (autocorrelation peak; EQUATIONS.md)", "2")
      .when("type", "rhythmic");
  s.number("basis_width", r(&RhythmicKeys::basis_width), "1/rad²", Range::positive(),
           "h of the von Mises basis functions exp(h (cos(phi − c_i) − 1))")
      .absent("2.5 n_basis", "125")
      .when("type", "rhythmic");
  s.number("amplitude", r(&RhythmicKeys::amplitude), "", Range::non_negative(),
           "r: the oscillation is r times the demonstration's around the anchor")
      .when("type", "rhythmic");
  s.list("anchor", r(&RhythmicKeys::anchor), ListSize::any(kMaxDemoDimensions), "position",
         Range::any(), "g: the centre of the oscillation, as many numbers as the demonstration's D")
      .absent("the demonstration's mean over its whole periods", "[0.5, 0, 0.5]")
      .when("type", "rhythmic");
  s.number("cycles", r(&RhythmicKeys::cycles), "", Range::positive(),
           "how many periods dmp-rollout rolls out (when `rollout.duration` is absent)")
      .when("type", "rhythmic");
  s.number("retarget_gain", r(&RhythmicKeys::retarget_gain), "", Range::positive(),
           "alpha_g of the critically damped filters that move the anchor and the amplitude to new "
           "values; 2: 95 % within 0.37 period")
      .when("type", "rhythmic");
  s.path("model", &DmpConfig::model,
         "a learned DMP (JSON model file of dmp-learn, docs/model_file.md) used instead of "
         "learning from `demo` (which must then be absent); the file fixes type, gains, basis and "
         "weights, so only `time_scale`, the stall keys (a discrete model) and `amplitude`, "
         "`anchor` and `cycles` (a "
         "rhythmic model, whose type the file gives) may be given with it")
      .absent("none (learn from demo)", "models/reach.json");
  // With `model` the type is the model file's (read_dmp_section, model_file.hpp): a rhythmic run's
  // keys with a model of another type are named as such rather than as unknown.
  s.before_unknown_keys([](const ConfigNode& section, const DmpConfig& c) {
    if (c.type == DmpType::kRhythmic || !section.has("model") || section.has("type")) return;
    for (const char* key : {"amplitude", "anchor", "cycles"}) {
      if (section.has(key)) {
        section[key].fail_with("only with a rhythmic model, expected no " + std::string(key) +
                               " with dmp.model of another type (the model file gives the type)");
      }
    }
  });
  s.validate([](const ConfigNode& section, DmpConfig& c) {
    if (!c.model.empty()) {
      for (const std::string& key : dmp_learning_keys()) {
        if (section.has(key)) {
          section[key].fail_with(
              "given by the model file " + c.model +
              ", expected only time_scale, the stall keys (a discrete model) and amplitude, "
              "anchor and cycles (a rhythmic model) with `model`");
        }
      }
      return;
    }
    if (c.type == DmpType::kRhythmic) {
      section.checked([&] { rhythmic_parameters(c).validate(); });
    } else {
      section.checked([&] { c.parameters.validate(); });
    }
  });
  return s;
}

}  // namespace

const Schema<DmpConfig>& dmp_schema() {
  static const Schema<DmpConfig> schema = make_dmp_schema();
  return schema;
}

const std::vector<std::string>& dmp_learning_keys() {
  static const std::vector<std::string> keys = {
      "type",         "alpha_z",      "beta_z",     "alpha_x",        "n_basis",  "forcing_scaling",
      "forcing_gate", "gate_window",  "regression", "regularization", "substeps", "period",
      "basis_width",  "retarget_gain"};
  return keys;
}

RhythmicParameters rhythmic_parameters(const DmpConfig& config) {
  const DmpParameters& p = config.parameters;
  RhythmicParameters r;
  r.alpha_z = p.alpha_z;
  r.beta_z = p.beta_z;
  r.n_basis = p.n_basis;
  r.regression = p.regression;
  r.regularization = p.regularization;
  r.substeps = p.substeps;
  r.basis_width = config.rhythmic.basis_width;
  r.retarget_gain = config.rhythmic.retarget_gain;
  return r;
}

DmpConfig parse_dmp(const ConfigNode& section) {
  DmpConfig config;
  dmp_schema().read(section, config);
  return config;
}

}  // namespace dmpfield
