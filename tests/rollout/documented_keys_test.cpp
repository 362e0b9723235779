// Every key config/README.md documents (its generated tables, parsed back) is accepted at its
// documented value (the default, or the example of a key without one): the files built from the
// tables load. With config_docs.check (the tables are what the code prints) this ties the README,
// the schemas and the parsing together.
#include <set>
#include <string>
#include <vector>

#include "dmp_rollout/experiment.hpp"
#include "rollout/readme_tables.hpp"

namespace {

using dmpfield::ConfigNode;
using dmpfield::test::documented_variants;
using dmpfield::test::ReadmeTable;

// Parsed as a file of config/, so that relative paths (demos/line.csv) are the README's.
ConfigNode parse(const std::string& yaml) {
  return ConfigNode::parse(yaml, dmpfield::test::repo_path("config/documented_keys.yaml"));
}

const std::vector<ReadmeTable>& tables() {
  static const std::vector<ReadmeTable> parsed = dmpfield::test::readme_tables();
  return parsed;
}

std::string first(const std::string& name) {
  return documented_variants(tables(), "dmp-rollout", name).front();
}

std::string obstacle_list() {
  std::string list;
  for (const std::string& entry : documented_variants(tables(), "dmp-rollout", "obstacles")) {
    list += (list.empty() ? "[" : ", ") + entry;
  }
  return list + "]";
}

dmpfield::rollout::Experiment load(const std::string& yaml) {
  try {
    return dmpfield::rollout::parse_experiment(parse(yaml));
  } catch (const dmpfield::ConfigError& error) {
    std::fprintf(stderr, "%s\nrefused: %s\n", yaml.c_str(), error.what());
    fail();
    std::abort();
  }
}

// dmp, demo (its first type, min_accel: a 6-DOF pose) and obstacles (one entry per field type),
// every key at its documented value.
void rollout_file_with_every_documented_key(void**) {
  const std::string yaml = "dmp: " + first("dmp") + "\ndemo: " + first("demo") +
                           "\nobstacles: " + obstacle_list() + "\n";
  const dmpfield::rollout::Experiment experiment = load(yaml);
  assert_int_equal(experiment.demo.dimensions(), 3);
  assert_true(experiment.demo.orientation.has_value());
  assert_int_equal(experiment.obstacles.size(), 2);
  assert_true(experiment.obstacles[0].field != experiment.obstacles[1].field);
}

// Each demonstration type on its own, with every key of its table.
void every_demo_type_is_accepted(void**) {
  const std::vector<std::string> demos = documented_variants(tables(), "dmp-rollout", "demo");
  assert_int_equal(demos.size(), 4);
  std::set<dmpfield::DemoType> types;
  for (const std::string& demo : demos) types.insert(load("demo: " + demo + "\n").demo.type);
  assert_int_equal(types.size(), 4);
}

// Every generated table is one these tests load (a new table needs its case here).
void every_generated_table_is_loaded(void**) {
  const std::set<std::string> loaded = {
      "dmp-rollout dmp",
      "dmp-rollout demo",
      "dmp-rollout demo:type=min_accel",
      "dmp-rollout demo:type=sine",
      "dmp-rollout demo:type=slerp",
      "dmp-rollout demo:type=csv",
      "dmp-rollout obstacles",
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
                   cmocka_unit_test(every_generated_table_is_loaded))
