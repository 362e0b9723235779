// SPDX-License-Identifier: BSD-3-Clause
#include "dmp_rollout/experiment.hpp"

#include <cmath>
#include <memory>
#include <sstream>

#include "dmpfield/config/model_file.hpp"
#include "dmpfield/config/obstacle_config.hpp"
#include "dmpfield/config/schema.hpp"

namespace dmpfield::rollout {

Experiment load_experiment(const std::string& path) {
  return parse_experiment(ConfigNode::load(path));
}

namespace {

// The sections of a dmp-rollout file, read in this order (rollout and obstacles depend on demo).
struct Sections {
  DmpConfig dmp;
  Demonstration demo;
  RolloutConfig rollout;
  std::vector<Obstacle> obstacles;
  double period = std::numeric_limits<double>::quiet_NaN();
  std::shared_ptr<const DmpModel> model;
};

// The dmp section; with `model` the file's DMP, its demonstration (as demo) and parameters, its
// time_scale unless the section gives one. A rhythmic model sets dmp.type rhythmic, its parameters
// and its period (as if the section had given them) and keeps the section's amplitude, anchor and
// cycles; its demonstration is its position part (an orientation it stores is the planner's).
void read_dmp(const ConfigNode& v, Sections& f) {
  std::shared_ptr<const DmpModel> model = read_dmp_section(v, f.dmp);
  if (!model) return;
  f.demo = model_demonstration(*model);
  if (model->type == ModelType::kRhythmic) {
    const RhythmicParameters& p = model->rhythmic->parameters();
    f.dmp.type = DmpType::kRhythmic;
    f.dmp.parameters.alpha_z = p.alpha_z;
    f.dmp.parameters.beta_z = p.beta_z;
    f.dmp.parameters.n_basis = p.n_basis;
    f.dmp.parameters.regression = p.regression;
    f.dmp.parameters.regularization = p.regularization;
    f.dmp.parameters.substeps = p.substeps;
    f.dmp.rhythmic.basis_width = p.basis_width;
    f.dmp.rhythmic.retarget_gain = p.retarget_gain;
    f.dmp.rhythmic.period = model->rhythmic->period();
    f.demo.orientation.reset();
  } else {
    f.dmp.parameters = model->parameters;
  }
  if (!v.has("time_scale")) f.dmp.time_scale = model->time_scale;
  f.model = std::move(model);
}

// dmp.type rhythmic: a position demonstration only, an anchor of its D, no rollout.goal, the period
// (given: within the demonstration; absent: estimated) and the default duration dmp.cycles periods.
void check_rhythmic(const ConfigNode& root, Sections& f) {
  if (f.dmp.type != DmpType::kRhythmic) return;
  const ConfigNode dmp = root["dmp"];
  const ConfigNode rollout = root["rollout"];
  if (!f.demo.position || f.demo.orientation) {
    root["demo"].fail_with(
        "a rhythmic DMP (dmp.type: rhythmic) learns a position, expected a demonstration with a "
        "position part and no orientation");
  }
  const Trajectory& demo = *f.demo.position;
  const RhythmicKeys& k = f.dmp.rhythmic;
  if (k.anchor.size() != 0 && k.anchor.size() != demo.dimensions()) {
    dmp["anchor"].fail("a list of " + std::to_string(demo.dimensions()) +
                       " numbers (as many as the position part of the demonstration)");
  }
  if (rollout.has("goal")) {
    rollout["goal"].fail_with("a rhythmic DMP has no goal, expected dmp.anchor instead");
  }
  if (std::isnan(k.period)) {
    f.period = root["demo"].checked([&] { return estimate_period(demo).period; });
  } else if (k.period > demo.duration()) {
    std::ostringstream expected;
    expected << "a number > 0 and at most the demonstration's duration " << demo.duration()
             << " s (it must hold a whole period)";
    dmp["period"].fail(expected.str());
  } else {
    f.period = k.period;
  }
  if (!rollout.has("duration")) {
    f.rollout.duration = k.cycles * f.period * f.dmp.time_scale;
    if (static_cast<double>(f.rollout.steps()) > kMaxRolloutSteps) {
      std::ostringstream expected;
      expected << "a number > 0 giving at most " << kMaxRolloutSteps
               << " steps of rollout.dt = " << f.rollout.dt << " s (period " << f.period << " s)";
      dmp["cycles"].fail(expected.str());
    }
  }
}

Schema<Sections> make_top_schema() {
  Schema<Sections> s("top");
  s.custom("dmp", "map", read_dmp, "DMP parameters, or the learned DMP of `dmp.model`")
      .absent("every key at its default", "");
  s.custom(
       "demo", "map",
       [](const ConfigNode& v, Sections& f) {
         if (!f.dmp.model.empty()) {
           if (v.defined()) {
             v.fail_with("not allowed with dmp.model (the model file holds its demonstration)");
           }
           return;
         }
         f.demo = parse_demonstration(v);
       },
       "the demonstration the DMP learns from")
      .absent("required unless dmp.model is given (then not allowed)", "");
  s.custom(
       "rollout", "map",
       [](const ConfigNode& v, Sections& f) {
         f.rollout = parse_rollout(v, f.demo, f.dmp.time_scale);
       },
       "integration step, duration and start/goal overrides")
      .absent("every key at its default", "");
  s.custom(
       "obstacles", "list of maps",
       [](const ConfigNode& v, Sections& f) {
         f.obstacles = parse_obstacles(v, f.demo.dimensions());
       },
       "obstacles and their potential fields")
      .absent("none", "");
  s.validate(check_rhythmic);
  return s;
}

const Schema<Sections>& top_schema() {
  static const Schema<Sections> schema = make_top_schema();
  return schema;
}

}  // namespace

Experiment parse_experiment(const ConfigNode& root) {
  Sections sections;
  top_schema().read(root, sections);
  return Experiment{root,
                    sections.dmp,
                    std::move(sections.demo),
                    sections.rollout,
                    std::move(sections.obstacles),
                    sections.period,
                    std::move(sections.model)};
}

std::vector<TableDoc> schema_tables() {
  std::vector<TableDoc> tables = {top_schema().doc("top"), dmp_schema().doc("dmp")};
  for (TableDoc& table : demo_tables()) tables.push_back(std::move(table));
  tables.push_back(rollout_table());
  tables.push_back(obstacle_schema().doc("obstacles"));
  return tables;
}

LearnedDmp learn(const Experiment& experiment) {
  const DmpParameters& parameters = experiment.dmp.parameters;
  const Demonstration& demo = experiment.demo;
  LearnedDmp learned;
  if (experiment.model) {  // loaded without learning
    const DmpModel& model = *experiment.model;
    if (model.pose) learned.pose.emplace(*model.pose);
    if (model.position) learned.position.emplace(*model.position);
    if (model.orientation) learned.orientation.emplace(*model.orientation);
    if (model.rhythmic) learned.rhythmic.emplace(*model.rhythmic);
    return learned;
  }
  experiment.root["demo"].checked([&] {
    if (experiment.dmp.type == DmpType::kRhythmic) {
      learned.rhythmic.emplace(rhythmic_parameters(experiment.dmp), *demo.position,
                               experiment.period);
    } else if (demo.position && demo.orientation) {
      learned.pose.emplace(parameters, *demo.position, *demo.orientation);
    } else if (demo.position) {
      learned.position.emplace(parameters, *demo.position);
    } else {
      learned.orientation.emplace(parameters, *demo.orientation);
    }
  });
  return learned;
}

}  // namespace dmpfield::rollout
