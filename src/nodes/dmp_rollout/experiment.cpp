// SPDX-License-Identifier: BSD-3-Clause
#include "dmp_rollout/experiment.hpp"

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
};

Schema<Sections> make_top_schema() {
  Schema<Sections> s("top");
  s.section("dmp", &Sections::dmp, dmp_schema(), "DMP parameters");
  s.custom(
       "demo", "map", [](const ConfigNode& v, Sections& f) { f.demo = parse_demonstration(v); },
       "the demonstration the DMP learns from")
      .required();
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
  return Experiment{root, sections.dmp, std::move(sections.demo), sections.rollout,
                    std::move(sections.obstacles)};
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
  experiment.root["demo"].checked([&] {
    if (demo.position && demo.orientation) {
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
