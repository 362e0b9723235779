// SPDX-License-Identifier: BSD-3-Clause
// Every key config/README.md documents (its generated tables, parsed back) is accepted at its
// documented value (the default, or the example of a key without one): the files built from the
// tables load, through the readers of dmp-rollout, dmp-planner and iiwa-sim. With
// config_docs.check (the tables are what the code prints) this ties the README, the schemas and
// the parsing together.
#include <filesystem>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "dmp_rollout/experiment.hpp"
#include "dmpfield/config/planner_config.hpp"
#include "iiwa_sim/sim_config.hpp"
// After the library's headers: it brings cmocka, whose fail() macro would clash with theirs.
#include "config/readme_tables.hpp"

namespace {

using dmpfield::ConfigNode;
using dmpfield::test::ReadmeTable;

// Parsed as a file of config/, so that relative paths (demos/line.csv) are the README's.
ConfigNode parse(const std::string& yaml) {
  return ConfigNode::parse(yaml, dmpfield::test::repo_path("config/documented_keys.yaml"));
}

const std::vector<ReadmeTable>& tables() {
  static const std::vector<ReadmeTable> parsed = dmpfield::test::readme_tables();
  return parsed;
}

// Runs read on the YAML; a ConfigError fails the test, printing the file and the message.
template <class Read>
auto accepted(const std::string& yaml, Read&& read) {
  try {
    return read(parse(yaml));
  } catch (const dmpfield::ConfigError& error) {
    std::fprintf(stderr, "%s\nrefused: %s\n", yaml.c_str(), error.what());
    fail();
    std::abort();
  }
}

// dmp.model (a learned DMP instead of the demo and the learning keys) excludes every other
// documented dmp key and the demo section: the files of every key leave it out, and
// documented_model_is_accepted loads it on its own.
std::string without_model(std::string yaml) {
  const std::string entry = ", model: models/reach.json";
  for (std::size_t at = yaml.find(entry); at != std::string::npos; at = yaml.find(entry)) {
    yaml.erase(at, entry.size());
  }
  return yaml;
}

std::string file_without_model(const std::vector<ReadmeTable>& tables, const std::string& program,
                               const std::vector<std::pair<std::string, std::string>>& overrides) {
  return without_model(dmpfield::test::documented_file(tables, program, overrides));
}

std::vector<std::string> variants_without_model(const std::vector<ReadmeTable>& tables,
                                                const std::string& program,
                                                const std::string& table) {
  std::vector<std::string> variants = dmpfield::test::documented_variants(tables, program, table);
  for (std::string& variant : variants) variant = without_model(variant);
  return variants;
}

dmpfield::rollout::Experiment experiment(const std::string& yaml) {
  return accepted(yaml,
                  [](const ConfigNode& root) { return dmpfield::rollout::parse_experiment(root); });
}

void expect_top_keys(const std::string& program, const std::vector<std::string>& keys) {
  const ReadmeTable* top = dmpfield::test::find_table(tables(), program, "top");
  assert_non_null(top);
  assert_true(dmpfield::test::table_keys(*top) == keys);
}

// dmp, demo (its first type, min_accel: a 6-DOF pose), rollout and obstacles (one entry per field
// type and one per shape other than sphere), every key at its documented value.
void rollout_file_with_every_documented_key(void**) {
  expect_top_keys("dmp-rollout", {"dmp", "demo", "rollout", "obstacles"});
  const dmpfield::rollout::Experiment e =
      experiment(file_without_model(tables(), "dmp-rollout", {}));
  assert_int_equal(e.demo.dimensions(), 3);
  assert_true(e.demo.orientation.has_value());
  assert_true(e.rollout.start && e.rollout.goal && e.rollout.start_velocity);
  assert_true(e.rollout.start_orientation && e.rollout.goal_orientation);
  assert_true(e.rollout.start_angular_velocity.has_value());
  // dynamic, static, steering, volumetric, modulation: five different fields; then a box, a
  // capsule and a plane: four shapes.
  assert_int_equal(e.obstacles.size(), 8);
  std::set<dmpfield::FieldType> fields;
  std::set<dmpfield::ShapeKind> shapes;
  for (const dmpfield::Obstacle& o : e.obstacles) {
    fields.insert(o.field);
    shapes.insert(o.shape);
  }
  assert_int_equal(fields.size(), 5);
  assert_int_equal(shapes.size(), 4);
}

// Each demonstration type on its own, with every key of its table.
void every_demo_type_is_accepted(void**) {
  const std::vector<std::string> demos = variants_without_model(tables(), "dmp-rollout", "demo");
  assert_int_equal(demos.size(), 4);
  std::set<dmpfield::DemoType> types;
  for (const std::string& demo : demos) types.insert(experiment("demo: " + demo + "\n").demo.type);
  assert_int_equal(types.size(), 4);
}

// Each dmp type with every key of its rows (type: rhythmic on a 3-D sine of period 2 s, which the
// documented period and anchor fit).
void every_dmp_type_is_accepted(void**) {
  const std::vector<std::string> dmps = variants_without_model(tables(), "dmp-rollout", "dmp");
  std::set<dmpfield::DmpType> types;
  for (const std::string& dmp : dmps) {
    const dmpfield::rollout::Experiment e =
        experiment("dmp: " + dmp +
                   "\ndemo: {type: sine, amplitude: [0.1, 0.05, 0.02], frequency: [0.5, 0.5, 1], "
                   "duration: 4}\n");
    types.insert(e.dmp.type);
  }
  assert_int_equal(types.size(), 2);
}

// dmp.model at its documented value (config/models/reach.json, a pose model of the iiwa) with the
// keys allowed beside it, in dmp-planner's and dmp-rollout's files.
void documented_model_is_accepted(void**) {
  const dmpfield::PlannerConfig planner = accepted(
      "dmp: {model: models/reach.json, time_scale: 2, stall_time: 0.5}\nplanner: {mode: pose}\n",
      [](const ConfigNode& root) { return dmpfield::parse_planner_config(root); });
  assert_non_null(planner.model.get());
  ASSERT_NEAR(planner.dmp.time_scale, 2.0, 0.0);
  const dmpfield::rollout::Experiment e = experiment("dmp: {model: models/reach.json}\n");
  assert_non_null(e.model.get());
  assert_true(e.demo.orientation.has_value());
}

// A planner file with every key of planner, planner.arm_avoidance, planner.arm_detour,
// planner.phase_stopping,
// planner.obstacle_defaults (once for each field type of the defaults), planner.obstacle_bounds
// and planner.goal_workspace.
void planner_file_with_every_documented_key(void**) {
  expect_top_keys("dmp-planner", {"dmp", "demo", "planner", "obstacles"});
  const std::vector<std::string> planners =
      variants_without_model(tables(), "dmp-planner", "planner");
  assert_int_equal(planners.size(), 5);  // one per field type of the defaults
  std::set<dmpfield::FieldType> fields;
  for (const std::string& planner : planners) {
    const std::string yaml = file_without_model(tables(), "dmp-planner", {{"planner", planner}});
    const dmpfield::PlannerConfig config =
        accepted(yaml, [](const ConfigNode& root) { return dmpfield::parse_planner_config(root); });
    assert_non_null(config.chain.get());
    assert_int_equal(config.planner.start_configuration.size(), 7);
    assert_int_equal(config.obstacles.size(), 8);  // one per field type and per shape but sphere
    fields.insert(config.planner.obstacle_defaults.field);
  }
  assert_int_equal(fields.size(), 5);
}

// One file per variant of `table` (plane, box, capsule: the shapes with keys of their own), each
// with every key; fixtures holds one entry per variant too.
void sim_file_with_every_documented_key(void**) {
  const std::vector<std::string> files = variants_without_model(tables(), "iiwa-sim", "top");
  assert_int_equal(files.size(), 3);
  std::set<dmpfield::ShapeKind> tables_read;
  for (const std::string& file : files) {
    const dmpfield::sim::SimConfig config = accepted(file, [](const ConfigNode& root) {
      return dmpfield::sim::parse_sim_config(root, dmpfield::test::repo_root());
    });
    assert_int_equal(config.physics.initial_q.size(), 7);
    assert_true(config.table.given);
    tables_read.insert(config.table.shape);
  }
  assert_int_equal(tables_read.size(), 3);
}

bool same_bounds(const dmpfield::ObstacleBounds& a, const dmpfield::ObstacleBounds& b) {
  return a.max_radius == b.max_radius && a.max_speed == b.max_speed &&
         a.workspace.min == b.workspace.min && a.workspace.max == b.workspace.max;
}

// Every committed configuration loads with the reader of its program: seed_*.yaml with
// dmp-rollout's, iiwa_*.yaml with dmp-planner's (URDF included), sim.yaml with iiwa-sim's. Each
// experiment's planner.obstacle_bounds equals sim.yaml's obstacle_bounds (config/README.md: keep
// the two equal, else one process avoids an obstacle the other refuses).
void every_committed_config_loads(void**) {
  int seeds = 0;
  int planners = 0;
  int sims = 0;
  const dmpfield::ObstacleBounds sim_bounds =
      dmpfield::sim::load_sim_config(dmpfield::test::repo_path("config/sim.yaml"),
                                     dmpfield::test::repo_root())
          .obstacle_bounds;
  for (const auto& entry :
       std::filesystem::directory_iterator(dmpfield::test::repo_path("config"))) {
    if (entry.path().extension() != ".yaml") continue;
    const std::string path = entry.path().string();
    const std::string name = entry.path().filename().string();
    try {
      if (name.rfind("seed_", 0) == 0) {
        dmpfield::rollout::load_experiment(path);
        ++seeds;
      } else if (name.rfind("iiwa_", 0) == 0) {
        const dmpfield::PlannerConfig config = dmpfield::load_planner_config(path);
        if (!same_bounds(config.planner.obstacle_bounds, sim_bounds)) {
          std::fprintf(stderr, "config/%s: planner.obstacle_bounds differ from sim.yaml's\n",
                       name.c_str());
          fail();
        }
        ++planners;
      } else if (name == "sim.yaml") {
        dmpfield::sim::load_sim_config(path, dmpfield::test::repo_root());
        ++sims;
      } else {
        std::fprintf(stderr, "config/%s: which program reads it? (add it here)\n", name.c_str());
        fail();
      }
    } catch (const dmpfield::ConfigError& error) {
      std::fprintf(stderr, "refused: %s\n", error.what());
      fail();
    }
  }
  assert_true(seeds > 0 && planners > 0);
  assert_int_equal(sims, 1);
}

// Every generated table is one these tests load (a new table needs its case here).
void every_generated_table_is_loaded(void**) {
  const std::set<std::string> loaded = {
      "dmp-rollout top",
      "dmp-rollout dmp",
      "dmp-rollout demo",
      "dmp-rollout demo:type=min_accel",
      "dmp-rollout demo:type=sine",
      "dmp-rollout demo:type=slerp",
      "dmp-rollout demo:type=csv",
      "dmp-rollout rollout",
      "dmp-rollout obstacles",
      "dmp-planner top",
      "dmp-planner planner",
      "dmp-planner planner.obstacle_defaults",
      "dmp-planner planner.arm_avoidance",
      "dmp-planner planner.phase_stopping",
      "dmp-planner planner.arm_detour",
      "dmp-planner planner.obstacle_bounds",
      "dmp-planner planner.goal_workspace",
      "iiwa-sim top",
      "iiwa-sim obstacle_bounds",
      "iiwa-sim table",
  };
  std::set<std::string> generated;
  for (const ReadmeTable& table : tables()) {
    const std::string name = table.program + " " + table.name;
    if (loaded.count(name) == 0) {
      std::fprintf(stderr, "config/README.md's table %s is loaded by no case\n", name.c_str());
    }
    assert_true(loaded.count(name) == 1);
    assert_true(!table.rows.empty());
    generated.insert(name);
  }
  assert_true(generated == loaded);
}

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(rollout_file_with_every_documented_key),
                   cmocka_unit_test(every_demo_type_is_accepted),
                   cmocka_unit_test(every_dmp_type_is_accepted),
                   cmocka_unit_test(planner_file_with_every_documented_key),
                   cmocka_unit_test(documented_model_is_accepted),
                   cmocka_unit_test(sim_file_with_every_documented_key),
                   cmocka_unit_test(every_committed_config_loads),
                   cmocka_unit_test(every_generated_table_is_loaded))
