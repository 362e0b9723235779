#include "dmpfield/config/obstacle_config.hpp"

namespace dmpfield {

Obstacle parse_obstacle(const ConfigNode& entry, int dimensions) {
  Obstacle obstacle;
  obstacle.field = entry.choice("field", FieldType::kDynamic,
                                {{"dynamic", FieldType::kDynamic}, {"static", FieldType::kStatic}});
  if (obstacle.field == FieldType::kDynamic) {
    entry.reject_unknown_keys(
        {"position", "velocity", "radius", "min_distance", "field", "lambda", "beta"});
  } else {
    entry.reject_unknown_keys(
        {"position", "velocity", "radius", "min_distance", "field", "eta", "influence"});
  }
  const std::string why = "the position part of the demonstration";
  obstacle.position = entry.vector("position", dimensions, why);
  obstacle.velocity = entry.has("velocity") ? FieldVector(entry.vector("velocity", dimensions, why))
                                            : FieldVector(FieldVector::Zero(dimensions));
  obstacle.radius = entry.number("radius", obstacle.radius, Range::non_negative());
  obstacle.min_distance = entry.number("min_distance", obstacle.min_distance, Range::positive());
  obstacle.lambda = entry.number("lambda", obstacle.lambda, Range::non_negative());
  obstacle.beta = entry.number("beta", obstacle.beta, Range::at_least(1.0));
  obstacle.eta = entry.number("eta", obstacle.eta, Range::non_negative());
  obstacle.influence =
      entry.number("influence", obstacle.influence, Range::above(obstacle.min_distance));
  entry.checked([&] { obstacle.validate(); });
  return obstacle;
}

std::vector<Obstacle> parse_obstacles(const ConfigNode& section, int dimensions) {
  std::vector<Obstacle> obstacles;
  if (!section.defined()) return obstacles;
  const std::vector<ConfigNode> entries = section.elements();
  if (!entries.empty() && dimensions == 0) {
    section.fail_with("obstacles act on the position part, but the demonstration has none");
  }
  if (!entries.empty() && dimensions > kMaxFieldDimension) {
    section.fail_with("obstacles act on at most " + std::to_string(kMaxFieldDimension) +
                      " dimensions, the demonstration has " + std::to_string(dimensions));
  }
  for (const ConfigNode& entry : entries) obstacles.push_back(parse_obstacle(entry, dimensions));
  return obstacles;
}

}  // namespace dmpfield
