// SPDX-License-Identifier: BSD-3-Clause
// Model files (include/dmpfield/config/model_file.hpp): a DMP learned from a configuration's
// demonstration, saved and loaded through `dmp: {model: FILE}`, rolls out as the learned one (to
// 1e-12) in dmp-planner's and dmp-rollout's configuration; a model of another mode, another
// robot's joints or a newer version is refused naming what differs; a missing, extra or
// out-of-range key is refused naming the file, the key, the value and the expectation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "dmp_rollout/experiment.hpp"
#include "dmp_rollout/rollout.hpp"
#include "dmpfield/config/data_dir.hpp"
#include "dmpfield/config/model_file.hpp"
#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/planner/planner.hpp"
#include "iiwa_start.hpp"
#include "rollout/rollout_support.hpp"

namespace {

using dmpfield::ConfigError;
using dmpfield::ConfigNode;
using dmpfield::DmpModel;
using dmpfield::PlannerConfig;
using dmpfield::PlannerDmp;
using dmpfield::test::ScratchDir;

constexpr double kSame = 1e-12;

// The largest difference of the two DMPs' rollouts from their own starts over 1.5 tau at 2 ms
// (positions; quaternion coefficients in pose mode).
double rollout_difference(const PlannerDmp& a, const PlannerDmp& b) {
  const double dt = 0.002;
  double worst = 0.0;
  if (a.rhythmic) {
    assert_non_null(b.rhythmic.get());
    dmpfield::RhythmicDmpRollout ra(*a.rhythmic, a.time_scale);
    dmpfield::RhythmicDmpRollout rb(*b.rhythmic, b.time_scale);
    const int steps = static_cast<int>(3.0 * ra.period() / dt);  // three periods
    for (int k = 0; k < steps; ++k) {
      ra.step(dt);
      rb.step(dt);
      worst = std::max(worst, (ra.position() - rb.position()).cwiseAbs().maxCoeff());
    }
    return worst;
  }
  if (a.pose) {
    assert_non_null(b.pose.get());
    dmpfield::PoseDmpRollout ra(*a.pose, a.time_scale);
    dmpfield::PoseDmpRollout rb(*b.pose, b.time_scale);
    const int steps = static_cast<int>(1.5 * ra.tau() / dt);
    for (int k = 0; k < steps; ++k) {
      assert_int_equal(static_cast<int>(ra.step(dt)), static_cast<int>(rb.step(dt)));
      worst = std::max(worst,
                       (ra.position().position() - rb.position().position()).cwiseAbs().maxCoeff());
      worst = std::max(
          worst, (ra.orientation().orientation().coeffs() - rb.orientation().orientation().coeffs())
                     .cwiseAbs()
                     .maxCoeff());
    }
    return worst;
  }
  assert_non_null(a.dmp.get());
  assert_non_null(b.dmp.get());
  dmpfield::DiscreteDmpRollout ra(*a.dmp, a.time_scale);
  dmpfield::DiscreteDmpRollout rb(*b.dmp, b.time_scale);
  const int steps = static_cast<int>(1.5 * ra.tau() / dt);
  for (int k = 0; k < steps; ++k) {
    ra.step(dt);
    rb.step(dt);
    worst = std::max(worst, (ra.position() - rb.position()).cwiseAbs().maxCoeff());
  }
  return worst;
}

dmpfield::ModelMode mode_of(const PlannerConfig& c) {
  switch (c.planner.mode) {
    case dmpfield::ControlMode::kPose:
      return dmpfield::ModelMode::kPose;
    case dmpfield::ControlMode::kPosition:
      return dmpfield::ModelMode::kPosition;
    case dmpfield::ControlMode::kJoint:
      break;
  }
  return dmpfield::ModelMode::kJoint;
}

// The model of a planner configuration's demonstration, as dmp-learn writes one.
DmpModel model_of(const PlannerConfig& c) {
  DmpModel m =
      dmpfield::make_model(c.dmp.parameters, c.dmp.time_scale, c.demo.position, c.demo.orientation);
  m.mode = mode_of(c);
  m.urdf = "iiwa14.urdf";
  m.joints = c.chain->joint_names();
  m.provenance.tool = "model_file_test";
  m.provenance.input = "config";
  return m;
}

const char* mode_text(dmpfield::ControlMode mode) {
  return mode == dmpfield::ControlMode::kPose       ? "pose"
         : mode == dmpfield::ControlMode::kPosition ? "position"
                                                    : "joint";
}

// Each of the three modes: learned from the file's demo, then saved, loaded without learning.
void planner_model_rolls_out_as_learned(void**) {
  for (const char* file :
       {"config/iiwa_6dof.yaml", "config/iiwa_cartesian.yaml", "config/iiwa_joint_space.yaml"}) {
    const ScratchDir scratch;
    const PlannerConfig learned = dmpfield::load_planner_config(dmpfield::test::repo_path(file));
    const std::string path = scratch.file("model.json");
    dmpfield::save_model(model_of(learned), path);
    const std::string yaml =
        "dmp: {model: model.json, time_scale: " + std::to_string(learned.dmp.time_scale) +
        "}\nplanner: {mode: " + mode_text(learned.planner.mode) + "}\n";
    const PlannerConfig loaded = dmpfield::load_planner_config(scratch.write("m.yaml", yaml));
    assert_non_null(loaded.model.get());
    const PlannerDmp a = dmpfield::learn_planner_dmp(learned);
    const PlannerDmp b = dmpfield::learn_planner_dmp(loaded);
    const double difference = rollout_difference(a, b);
    std::printf("%s: learned vs loaded model, largest rollout difference %.3g\n", file, difference);
    assert_true(difference <= kSame);
    assert_true(a.path.isApprox(b.path, 0.0) || (a.path - b.path).cwiseAbs().maxCoeff() == 0.0);
    // Saved again, the file is the same (every number round-trips).
    assert_string_equal(dmpfield::model_to_json(*loaded.model).c_str(),
                        dmpfield::model_to_json(model_of(learned)).c_str());
  }
}

// The rhythmic model of a planner configuration's periodic demonstration (dmp.type rhythmic).
DmpModel rhythmic_model_of(const PlannerConfig& c) {
  DmpModel m =
      dmpfield::make_rhythmic_model(dmpfield::rhythmic_parameters(c.dmp), c.dmp.rhythmic.period,
                                    c.dmp.time_scale, *c.demo.position, c.demo.orientation);
  m.mode = mode_of(c);
  m.urdf = "iiwa14.urdf";
  m.joints = c.chain->joint_names();
  m.provenance.tool = "model_file_test";
  m.provenance.input = "config";
  return m;
}

// config/iiwa_wiping.yaml's rhythmic DMP: learned, saved as a version 2 model of type rhythmic,
// loaded without learning: the same rollout over three periods, and the same file saved again.
void rhythmic_model_rolls_out_as_learned(void**) {
  const ScratchDir scratch;
  const PlannerConfig learned =
      dmpfield::load_planner_config(dmpfield::test::repo_path("config/iiwa_wiping.yaml"));
  const std::string path = scratch.file("wiping.json");
  dmpfield::save_model(rhythmic_model_of(learned), path);
  const PlannerConfig loaded = dmpfield::load_planner_config(
      scratch.write("m.yaml", "dmp: {model: wiping.json}\nplanner: {mode: pose}\n"));
  assert_non_null(loaded.model.get());
  assert_true(loaded.dmp.type == dmpfield::DmpType::kRhythmic);
  const PlannerDmp a = dmpfield::learn_planner_dmp(learned);
  const PlannerDmp b = dmpfield::learn_planner_dmp(loaded);
  assert_non_null(b.rhythmic.get());
  assert_true(a.held_orientation.has_value() == b.held_orientation.has_value());
  const double difference = rollout_difference(a, b);
  std::printf(
      "iiwa_wiping.yaml: learned vs loaded rhythmic model, largest rollout difference "
      "%.3g\n",
      difference);
  assert_true(difference <= kSame);
  assert_string_equal(dmpfield::model_to_json(*loaded.model).c_str(),
                      dmpfield::model_to_json(rhythmic_model_of(learned)).c_str());
  // A rhythmic model is refused in joint mode, naming why.
  try {
    dmpfield::load_planner_config(
        scratch.write("j.yaml", "dmp: {model: wiping.json}\nplanner: {mode: joint}\n"));
    fail();
  } catch (const ConfigError& e) {
    assert_non_null(std::strstr(e.what(), "was learned for mode pose"));
  }
}

// dmp-rollout's configuration with `dmp: {model}`: the same DMP as learning from its demo.
void rollout_model_rolls_out_as_learned(void**) {
  const ScratchDir scratch;
  const auto learned_experiment =
      dmpfield::rollout::load_experiment(dmpfield::test::repo_path("config/seed_6dof.yaml"));
  const auto learned = dmpfield::rollout::learn(learned_experiment);
  assert_true(learned.pose.has_value());
  DmpModel m =
      dmpfield::make_model(learned_experiment.dmp.parameters, learned_experiment.dmp.time_scale,
                           learned_experiment.demo.position, learned_experiment.demo.orientation);
  m.provenance.tool = "model_file_test";
  m.provenance.input = "config";
  dmpfield::save_model(m, scratch.file("model.json"));
  const auto experiment = dmpfield::rollout::load_experiment(
      scratch.write("r.yaml", "dmp: {model: model.json}\nrollout: {dt: 0.002}\n"));
  const auto loaded = dmpfield::rollout::learn(experiment);
  assert_true(loaded.pose.has_value());
  PlannerDmp a, b;
  a.pose = std::make_shared<const dmpfield::PoseDmp>(*learned.pose);
  b.pose = std::make_shared<const dmpfield::PoseDmp>(*loaded.pose);
  a.time_scale = learned_experiment.dmp.time_scale;
  b.time_scale = experiment.dmp.time_scale;
  const double difference = rollout_difference(a, b);
  std::printf("seed_6dof.yaml in dmp-rollout: largest rollout difference %.3g\n", difference);
  assert_true(difference <= kSame);
}

std::string pose_model_text();

// The rollout CSV of an experiment (17 digits: the doubles as computed) and its summary.
struct Rolled {
  dmpfield::test::Csv csv;
  dmpfield::rollout::Summary summary;
};

Rolled roll(const dmpfield::rollout::Experiment& experiment, const ScratchDir& scratch,
            const std::string& name) {
  const dmpfield::rollout::LearnedDmp dmp = dmpfield::rollout::learn(experiment);
  Rolled rolled;
  {
    std::ofstream csv(scratch.file(name));
    rolled.summary = dmpfield::rollout::simulate(experiment, dmp, csv, 17);
  }
  rolled.csv = dmpfield::test::read_csv(scratch.file(name));
  return rolled;
}

// dmp-rollout with a rhythmic model (config/seed_rhythmic.yaml's DMP learned, saved, loaded through
// `dmp: {model}` with the file's amplitude 1.2, anchor and 10 cycles, and its sphere): the same
// rollout as learning from the demonstration, to 1e-12 at every step; the amplitude and the anchor
// are the configured ones (the rollout circles the anchor 1.2 times as wide as the demonstration).
void rollout_rhythmic_model_rolls_out_as_learned(void**) {
  const ScratchDir scratch;
  const auto learned_experiment =
      dmpfield::rollout::load_experiment(dmpfield::test::repo_path("config/seed_rhythmic.yaml"));
  assert_true(learned_experiment.dmp.type == dmpfield::DmpType::kRhythmic);
  DmpModel m = dmpfield::make_rhythmic_model(
      dmpfield::rhythmic_parameters(learned_experiment.dmp), learned_experiment.period,
      learned_experiment.dmp.time_scale, *learned_experiment.demo.position, std::nullopt);
  m.provenance.tool = "model_file_test";
  m.provenance.input = "config";
  dmpfield::save_model(m, scratch.file("rhythmic.json"));
  const auto experiment = dmpfield::rollout::load_experiment(scratch.write(
      "r.yaml",
      "dmp: {model: rhythmic.json, amplitude: 1.2, anchor: [0.5, 0.02, 0.3], cycles: 10}\n"
      "rollout: {dt: 0.001}\n"
      "obstacles:\n"
      "  - {position: [0.585, 0.08, 0.3], radius: 0.015, field: dynamic, lambda: 0.2, beta: 2}\n"));
  assert_non_null(experiment.model.get());
  assert_true(experiment.dmp.type == dmpfield::DmpType::kRhythmic);
  ASSERT_NEAR(experiment.period, learned_experiment.period, 0.0);
  const Rolled a = roll(learned_experiment, scratch, "learned.csv");
  const Rolled b = roll(experiment, scratch, "loaded.csv");
  assert_true(b.summary.rhythmic);
  assert_int_equal(a.csv.rows.size(), b.csv.rows.size());
  assert_true(a.csv.rows.size() > 10000);  // 10 cycles of 2 s at 1 ms
  // t, y1..y3, v1..v3: every step the same.
  double worst = 0.0;
  for (std::size_t k = 0; k < a.csv.rows.size(); ++k) {
    for (std::size_t c = 0; c < 7; ++c) {
      worst = std::max(worst, std::fabs(a.csv.rows[k][c] - b.csv.rows[k][c]));
    }
  }
  assert_string_equal(b.csv.header[1].c_str(), "y1");
  assert_string_equal(b.csv.header[6].c_str(), "v3");
  std::printf(
      "seed_rhythmic.yaml in dmp-rollout: learned vs loaded rhythmic model, largest difference of "
      "t, y, v over %zu steps %.3g; cycle deviation %.3g / %.3g, min clearance %.4g / %.4g\n",
      a.csv.rows.size(), worst, a.summary.cycle_deviation, b.summary.cycle_deviation,
      a.summary.min_clearance, b.summary.min_clearance);
  assert_true(worst <= kSame);
  ASSERT_NEAR(b.summary.min_clearance, a.summary.min_clearance, kSame);
  // The configured anchor and amplitude (without the sphere, which bends the stroke): over the
  // last cycle, y1 spans 1.2 times the demonstration's 0.2 m about x = 0.5 and y2 is centred on
  // 0.02 (the demonstration's on 0).
  const auto free = dmpfield::rollout::load_experiment(scratch.write(
      "f.yaml",
      "dmp: {model: rhythmic.json, amplitude: 1.2, anchor: [0.5, 0.02, 0.3], cycles: 10}\n"
      "rollout: {dt: 0.001}\n"));
  const Rolled c = roll(free, scratch, "free.csv");
  const std::size_t period = static_cast<std::size_t>(std::lround(free.period / 0.001));
  double x_min = INFINITY, x_max = -INFINITY, y_sum = 0.0;
  for (std::size_t k = c.csv.rows.size() - period; k < c.csv.rows.size(); ++k) {
    x_min = std::min(x_min, c.csv.rows[k][1]);
    x_max = std::max(x_max, c.csv.rows[k][1]);
    y_sum += c.csv.rows[k][2];
  }
  std::printf("without the sphere, last cycle: x in [%.5f, %.5f], mean y %.5f\n", x_min, x_max,
              y_sum / period);
  ASSERT_NEAR(x_max - x_min, 1.2 * 0.2, 2e-3);
  ASSERT_NEAR(0.5 * (x_max + x_min), 0.5, 1e-3);
  ASSERT_NEAR(y_sum / period, 0.02, 1e-3);
}

// The amplitude and the anchor of a rhythmic model: refused out of range, naming the file, the key,
// the value and the expectation, in dmp-rollout's and dmp-planner's configurations (exit code 2
// from the programs), and refused with a model of another type.
void rhythmic_model_keys_out_of_range_are_refused(void**) {
  const ScratchDir scratch;
  const PlannerConfig wiping =
      dmpfield::load_planner_config(dmpfield::test::repo_path("config/iiwa_wiping.yaml"));
  dmpfield::save_model(rhythmic_model_of(wiping), scratch.file("wiping.json"));
  const std::string negative =
      scratch.write("n.yaml", "dmp: {model: wiping.json, amplitude: -1}\n");
  const std::string two = scratch.write("a.yaml", "dmp: {model: wiping.json, anchor: [0.5, 0]}\n");
  dmpfield::test::expect_error([&] { dmpfield::rollout::load_experiment(negative); },
                               negative + ": dmp.amplitude = -1: expected a number >= 0");
  dmpfield::test::expect_error([&] { dmpfield::load_planner_config(negative); },
                               negative + ": dmp.amplitude = -1: expected a number >= 0");
  dmpfield::test::expect_error(
      [&] { dmpfield::rollout::load_experiment(two); },
      two +
          ": dmp.anchor = [0.5, 0]: expected a list of 3 numbers (as many as the position part "
          "of the demonstration)");
  dmpfield::test::expect_error(
      [&] { dmpfield::load_planner_config(two); },
      two +
          ": dmp.anchor = [0.5, 0]: expected 3 numbers (m, world frame: the control point's "
          "anchor)");
  for (const std::string& program : {std::string("dmp-rollout"), std::string("dmp-planner")}) {
    const std::vector<std::string> args =
        program == "dmp-planner"
            ? std::vector<std::string>{"--config", negative, "--lcm-url", "memq://"}
            : std::vector<std::string>{negative};
    const dmpfield::test::Run run = dmpfield::test::run_program(
        scratch, dmpfield::test::environment("DMPFIELD_BIN") + "/" + program, args);
    if (run.code != 2) std::fprintf(stderr, "%s stderr: %s", program.c_str(), run.err.c_str());
    assert_int_equal(run.code, 2);
    ASSERT_CONTAINS(dmpfield::test::last_line(run.err),
                    negative + ": dmp.amplitude = -1: expected a number >= 0");
  }
  // With a discrete model, and in a discrete configuration, the rhythmic keys are refused.
  scratch.write("pose.json", pose_model_text());
  const std::string discrete = scratch.write("d.yaml", "dmp: {model: pose.json, amplitude: 0.5}\n");
  dmpfield::test::expect_error([&] { dmpfield::load_planner_config(discrete); },
                               discrete +
                                   ": dmp.amplitude: only with a rhythmic model, expected no "
                                   "amplitude with dmp.model of another type (the model file "
                                   "gives the type)");
  const std::string demo = scratch.write(
      "e.yaml",
      "dmp: {anchor: [0, 0, 0]}\ndemo: {type: min_accel, start: [0, 0, 0], goal: [1, 1, "
      "1], duration: 1}\n");
  try {
    dmpfield::rollout::load_experiment(demo);
    fail();
  } catch (const ConfigError& e) {
    ASSERT_CONTAINS(std::string(e.what()), demo + ": dmp.anchor: unknown key (expected one of:");
  }
}

// dmp-planner with a rhythmic model and dmp.amplitude, dmp.anchor: the same commands, tick by tick
// in a kinematic closed loop (q += q_dot dt), as iiwa_wiping.yaml learned from its demonstration
// with the same keys; the approach goes to the configured anchor and the cycles circle it at half
// the demonstration's radius. (The still bottle is left out: at half the radius it is out of
// reach.)
void planner_rhythmic_model_takes_amplitude_and_anchor(void**) {
  const ScratchDir scratch;
  std::string text =
      dmpfield::test::read_text(dmpfield::test::repo_path("config/iiwa_wiping.yaml"));
  const std::size_t dmp_at = text.find("dmp: {");
  const std::size_t obstacles_at = text.find("obstacles:");
  const std::size_t planner_at = text.find("planner:");
  assert_true(dmp_at != std::string::npos && obstacles_at != std::string::npos &&
              planner_at != std::string::npos && dmp_at < obstacles_at &&
              obstacles_at < planner_at);
  const std::string keys = "amplitude: 0.5, anchor: [0.58, 0.03, 0.31]";
  const std::string planner = text.substr(planner_at) +
                              "  urdf: " + dmpfield::test::repo_path("config/robots/iiwa14.urdf") +
                              "\n";
  std::string demo = text.substr(dmp_at, obstacles_at - dmp_at);
  const std::size_t close = demo.find('}');
  demo.insert(close, ", " + keys);
  PlannerConfig learned = dmpfield::load_planner_config(scratch.write("l.yaml", demo + planner));
  learned.planner.cycles = 3;
  dmpfield::save_model(rhythmic_model_of(learned), scratch.file("wiping.json"));
  PlannerConfig loaded = dmpfield::load_planner_config(
      scratch.write("m.yaml", "dmp: {model: wiping.json, " + keys + "}\n" + planner));
  loaded.planner.cycles = 3;
  const PlannerDmp dmp = dmpfield::learn_planner_dmp(loaded);
  ASSERT_NEAR(dmp.amplitude, 0.5, 0.0);
  assert_int_equal(dmp.anchor.size(), 3);
  const Eigen::Vector3d anchor(0.58, 0.03, 0.31);
  dmpfield::Planner a = dmpfield::make_planner(learned);
  dmpfield::Planner b = dmpfield::make_planner(loaded);
  Eigen::VectorXd qa = dmpfield::test::start_q(), qb = qa;
  Eigen::VectorXd dqa = Eigen::VectorXd::Zero(7), dqb = dqa;
  double worst = 0.0, radius = 0.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int in_third = 0;
  bool done = false;
  for (int k = 0; k < 40000 && !done; ++k) {
    const dmpfield::PlannerOutput& oa = a.tick(qa, dqa);
    const dmpfield::PlannerOutput& ob = b.tick(qb, dqb);
    worst = std::max(worst, (oa.joint_velocity - ob.joint_velocity).cwiseAbs().maxCoeff());
    assert_true(ob.joint_velocity.allFinite());
    if (ob.state == dmpfield::PlannerState::kRunning && b.cycles() >= 2.0 && b.cycles() < 3.0) {
      sum += ob.measured_position;
      ++in_third;
      radius = std::max(radius, (ob.measured_position - anchor).norm());
    }
    done = ob.state == dmpfield::PlannerState::kDone;
    dqa = oa.joint_velocity;
    dqb = ob.joint_velocity;
    qa += dqa * a.period();
    qb += dqb * b.period();
  }
  const Eigen::Vector3d centre = sum / std::max(in_third, 1);
  std::printf(
      "iiwa_wiping.yaml, amplitude 0.5 and anchor [0.58, 0.03, 0.31]: learned vs model, largest "
      "command difference %.3g rad/s; cycle 3 centred %.2e m from the anchor, radius %.4f m; "
      "done %d, %.2e m from the anchor\n",
      worst, (centre - anchor).norm(), radius, done ? 1 : 0,
      (b.output().measured_position - anchor).norm());
  assert_true(done);
  assert_true(worst <= kSame);
  assert_true(in_third > 1000);
  ASSERT_BELOW((centre - anchor).norm(), 2e-3);
  ASSERT_NEAR(radius, 0.5 * 0.12, 3e-3);
  ASSERT_BELOW((b.output().measured_position - anchor).norm(), 1e-3);
}

// A saved model of config/iiwa_6dof.yaml's demonstration as JSON text, for editing.
std::string pose_model_text() {
  const PlannerConfig c =
      dmpfield::load_planner_config(dmpfield::test::repo_path("config/iiwa_6dof.yaml"));
  return dmpfield::model_to_json(model_of(c));
}

void expect_refused(const std::string& text, const std::string& message) {
  try {
    dmpfield::parse_model(text, "m.json");
  } catch (const ConfigError& e) {
    if (std::string(e.what()).find(message) == std::string::npos) {
      std::fprintf(stderr, "message: %s\nexpected to contain: %s\n", e.what(), message.c_str());
      fail();
    }
    return;
  }
  std::fprintf(stderr, "expected ConfigError containing: %s\n", message.c_str());
  fail();
}

// The saved model of iiwa_6dof.yaml edited by edit, as text.
template <class Edit>
std::string edited(Edit&& edit) {
  nlohmann::json doc = nlohmann::json::parse(pose_model_text());
  edit(doc);
  return doc.dump(1);
}

void bad_model_files_are_refused(void**) {
  const std::string good = pose_model_text();
  dmpfield::parse_model(good, "m.json");  // the unedited file loads
  expect_refused("{", "m.json: not a JSON document");
  expect_refused(edited([](nlohmann::json& d) { d["schema"] = "other"; }),
                 "m.json: schema = \"other\": expected \"dmpfield.model\"");
  expect_refused(edited([](nlohmann::json& d) { d["version"] = 3; }),
                 "m.json: version: version 3 is newer than this program reads (2)");
  // Missing, extra, out-of-range keys and a wrong unit.
  expect_refused(edited([](nlohmann::json& d) { d.erase("mode"); }),
                 "m.json: mode: missing key (expected mode in (top level))");
  expect_refused(edited([](nlohmann::json& d) { d["position"].erase("goal"); }),
                 "m.json: position.goal: missing key (expected goal in position)");
  expect_refused(edited([](nlohmann::json& d) { d["colour"] = 1; }),
                 "m.json: colour: unknown key (expected one of: schema, version, type, mode");
  expect_refused(edited([](nlohmann::json& d) { d["parameters"]["alpha_z"]["value"] = -25.0; }),
                 "m.json: parameters.alpha_z.value = -25.0: expected a number > 0");
  expect_refused(edited([](nlohmann::json& d) { d["parameters"]["n_basis"]["value"] = 1; }),
                 "m.json: parameters.n_basis.value = 1: expected an integer in [2, 1000]");
  expect_refused(edited([](nlohmann::json& d) { d["parameters"]["n_basis"]["unit"] = "s"; }),
                 "m.json: parameters.n_basis.unit = \"s\": expected \"basis functions\"");
  expect_refused(
      edited([](nlohmann::json& d) { d["type"] = "spline"; }),
      "m.json: type = \"spline\": expected one of: discrete, quaternion, pose, rhythmic");
  expect_refused(edited([](nlohmann::json& d) { d["provenance"]["filter"] = "kalman"; }),
                 "m.json: provenance.filter = \"kalman\": expected one of: none, savitzky_golay");
  expect_refused(edited([](nlohmann::json& d) { d["position"]["weights"]["value"][0][1] = "x"; }),
                 "m.json: position.weights.value[0][1] = \"x\": expected a number");
  expect_refused(edited([](nlohmann::json& d) { d["orientation"]["goal"]["value"][0] = 2.0; }),
                 "m.json: orientation.goal.value = [2.0,");
}

// The planner refuses a model of another mode or another robot's joints, naming what differs.
// The keys of a saved pose model (with one source) as schema paths ("a.b", list entries "a[]"),
// quantities ({value, unit}) as leaves with their unit.
void walk_keys(const nlohmann::json& map, const std::string& prefix,
               std::vector<std::pair<std::string, std::string>>& out) {
  for (const auto& item : map.items()) {
    const std::string path = prefix.empty() ? item.key() : prefix + "." + item.key();
    const nlohmann::json& v = item.value();
    if (v.is_object() && v.size() == 2 && v.contains("value") && v.contains("unit")) {
      out.emplace_back(path, v["unit"].get<std::string>());
    } else if (v.is_object()) {
      out.emplace_back(path, "");
      walk_keys(v, path, out);
    } else if (v.is_array() && !v.empty() && v[0].is_object()) {
      out.emplace_back(path, "");
      walk_keys(v[0], path + "[]", out);
    } else {
      out.emplace_back(path, "");
    }
  }
}

// The json node at a schema path (list entries: the first), and its parent map.
nlohmann::json& at_path(nlohmann::json& doc, const std::string& path) {
  nlohmann::json* node = &doc;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    std::string key =
        path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    const bool entry = key.size() > 2 && key.compare(key.size() - 2, 2, "[]") == 0;
    if (entry) key.resize(key.size() - 2);
    node = &(*node)[key];
    if (entry) node = &(*node)[0];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return *node;
}

// Every key of the schema is in a saved pose model (with a source) or a rhythmic one; each is
// printed; a quantity's unit is the schema's; without any key the file is refused naming it; a map
// of the schema takes no other key.
void the_schema_lists_every_key_the_loader_checks(void**) {
  nlohmann::json pose = nlohmann::json::parse(pose_model_text());
  pose["provenance"]["sources"] =
      nlohmann::json::array({{{"path", "demo.lcm"}, {"sha256", std::string(64, 'a')}}});
  const PlannerConfig wiping =
      dmpfield::load_planner_config(dmpfield::test::repo_path("config/iiwa_wiping.yaml"));
  const nlohmann::json rhythmic =
      nlohmann::json::parse(dmpfield::model_to_json(rhythmic_model_of(wiping)));
  const std::vector<dmpfield::ModelSchemaKey>& schema = dmpfield::model_schema();
  const std::string printed = dmpfield::model_schema_markdown();
  std::vector<std::string> seen;
  for (const nlohmann::json& doc : {pose, rhythmic}) {
    dmpfield::parse_model(doc.dump(), "m.json");  // each loads as it is
    std::vector<std::pair<std::string, std::string>> keys;
    walk_keys(doc, "", keys);
    for (const auto& [path, unit] : keys) {
      const auto it =
          std::find_if(schema.begin(), schema.end(),
                       [&](const dmpfield::ModelSchemaKey& k) { return path == k.key; });
      if (it == schema.end()) std::fprintf(stderr, "%s: not in the schema\n", path.c_str());
      assert_true(it != schema.end());
      if (std::find(seen.begin(), seen.end(), path) == seen.end()) seen.push_back(path);
      assert_true(printed.find("| `" + path + "` |") != std::string::npos);
      const std::string expected = std::string(it->unit) == "M"     ? "m"
                                   : std::string(it->unit) == "M/s" ? "m/s"
                                                                    : it->unit;
      if (!unit.empty()) assert_string_equal(unit.c_str(), expected.c_str());
      nlohmann::json without = doc;
      const std::size_t dot = path.rfind('.');
      const std::string parent = dot == std::string::npos ? "" : path.substr(0, dot);
      const std::string leaf = dot == std::string::npos ? path : path.substr(dot + 1);
      (parent.empty() ? without : at_path(without, parent)).erase(leaf);
      std::string shown = path;
      for (std::size_t at; (at = shown.find("[]")) != std::string::npos;) {
        shown.replace(at, 2, "[0]");
      }
      expect_refused(without.dump(), "m.json: " + shown + ": missing key");
      nlohmann::json copy = doc;
      nlohmann::json& node = at_path(copy, path);
      if (node.is_object() && !(node.size() == 2 && node.contains("unit"))) {
        nlohmann::json extra = doc;
        at_path(extra, path)["zz_extra"] = 1;
        expect_refused(extra.dump(), "m.json: " + shown + ".zz_extra: unknown key");
      }
    }
  }
  assert_int_equal(seen.size(), schema.size());  // no schema key that neither file has
}

// A version 1 file (no `rhythmic` key) still loads; with the key it is refused.
void version_1_files_still_load(void**) {
  nlohmann::json doc = nlohmann::json::parse(pose_model_text());
  doc["version"] = 1;
  doc.erase("rhythmic");
  dmpfield::parse_model(doc.dump(), "m.json");
  doc["rhythmic"] = nullptr;
  expect_refused(doc.dump(), "m.json: rhythmic: unknown key");
  assert_non_null(std::strstr(
      dmpfield::model_to_json(dmpfield::parse_model(pose_model_text(), "m.json")).c_str(),
      "\"version\": 2"));
}

void planner_refuses_a_model_that_does_not_fit(void**) {
  const ScratchDir scratch;
  scratch.write("pose.json", pose_model_text());
  dmpfield::test::expect_error(
      [&] {
        dmpfield::load_planner_config(
            scratch.write("a.yaml", "dmp: {model: pose.json}\nplanner: {mode: position}\n"));
      },
      scratch.file("a.yaml") + ": dmp.model: " + scratch.file("pose.json") +
          " was learned for mode pose, expected planner.mode position");
  scratch.write("other.json",
                edited([](nlohmann::json& d) { d["robot"]["joints"][2] = "lbr_joint_3"; }));
  dmpfield::test::expect_error(
      [&] { dmpfield::load_planner_config(scratch.write("b.yaml", "dmp: {model: other.json}\n")); },
      scratch.file("b.yaml") + ": dmp.model: " + scratch.file("other.json") +
          " is for another robot: joint 3 is lbr_joint_3, the chain's is iiwa_joint_3 "
          "(planner.urdf " +
          dmpfield::data_dir() + "/robots/iiwa14.urdf)");
  dmpfield::test::expect_error(
      [&] {
        dmpfield::load_planner_config(
            scratch.write("c.yaml", "dmp: {model: pose.json, alpha_z: 20}\n"));
      },
      scratch.file("c.yaml") + ": dmp.alpha_z: given by the model file " +
          scratch.file("pose.json") +
          ", expected only time_scale, the stall keys (a discrete model) and amplitude, anchor and "
          "cycles (a rhythmic model) with `model`");
  dmpfield::test::expect_error(
      [&] {
        dmpfield::load_planner_config(
            scratch.write("d.yaml", "dmp: {model: pose.json}\ndemo: {type: csv, path: x.csv}\n"));
      },
      scratch.file("d.yaml") +
          ": demo: not allowed with dmp.model (the model file holds its demonstration)");
  // A broken model file: the configuration's key, then the model file's key.
  scratch.write("v2.json", edited([](nlohmann::json& d) { d["version"] = 3; }));
  dmpfield::test::expect_error(
      [&] { dmpfield::load_planner_config(scratch.write("e.yaml", "dmp: {model: v2.json}\n")); },
      scratch.file("e.yaml") + ": dmp.model: " + scratch.file("v2.json") +
          ": version: version 3 is newer than this program reads (2): upgrade dmpfield or learn "
          "the model again");
}

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(planner_model_rolls_out_as_learned),
                   cmocka_unit_test(rollout_model_rolls_out_as_learned),
                   cmocka_unit_test(bad_model_files_are_refused),
                   cmocka_unit_test(the_schema_lists_every_key_the_loader_checks),
                   cmocka_unit_test(rhythmic_model_rolls_out_as_learned),
                   cmocka_unit_test(rollout_rhythmic_model_rolls_out_as_learned),
                   cmocka_unit_test(rhythmic_model_keys_out_of_range_are_refused),
                   cmocka_unit_test(planner_rhythmic_model_takes_amplitude_and_anchor),
                   cmocka_unit_test(version_1_files_still_load),
                   cmocka_unit_test(planner_refuses_a_model_that_does_not_fit))
