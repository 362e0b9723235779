#include "dmp_rollout/experiment.hpp"

#include "dmpfield/config/obstacle_config.hpp"

namespace dmpfield::rollout {

Experiment load_experiment(const std::string& path) {
  return parse_experiment(ConfigNode::load(path));
}

Experiment parse_experiment(const ConfigNode& root) {
  root.reject_unknown_keys({"dmp", "demo", "rollout", "obstacles"});
  const DmpConfig dmp = parse_dmp(root["dmp"]);
  Demonstration demo = parse_demonstration(root["demo"]);
  const RolloutConfig rollout = parse_rollout(root["rollout"], demo, dmp.time_scale);
  std::vector<Obstacle> obstacles = parse_obstacles(root["obstacles"], demo.dimensions());
  return Experiment{root, dmp, std::move(demo), rollout, std::move(obstacles)};
}

std::vector<TableDoc> schema_tables() {
  std::vector<TableDoc> tables = {dmp_schema().doc("dmp")};
  for (TableDoc& table : demo_tables()) tables.push_back(std::move(table));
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
