#include "dmpfield/config/obstacle_config.hpp"

namespace dmpfield {

void parse_field(const ConfigNode& map, const std::vector<std::string>& others,
                 Obstacle& obstacle) {
  obstacle.field = map.choice("field", obstacle.field,
                              {{"dynamic", FieldType::kDynamic}, {"static", FieldType::kStatic}});
  std::vector<std::string> allowed = others;
  allowed.insert(allowed.end(), {"min_distance", "field"});
  if (obstacle.field == FieldType::kDynamic) {
    allowed.insert(allowed.end(), {"lambda", "beta"});
  } else {
    allowed.insert(allowed.end(), {"eta", "influence"});
  }
  map.reject_unknown_keys(allowed);
  obstacle.min_distance = map.number("min_distance", obstacle.min_distance, Range::positive());
  obstacle.lambda = map.number("lambda", obstacle.lambda, Range::non_negative());
  obstacle.beta = map.number("beta", obstacle.beta, Range::at_least(1.0));
  obstacle.eta = map.number("eta", obstacle.eta, Range::non_negative());
  obstacle.influence =
      map.number("influence", obstacle.influence, Range::above(obstacle.min_distance));
}

Obstacle parse_obstacle(const ConfigNode& entry, int dimensions) {
  Obstacle obstacle;
  parse_field(entry, {"position", "velocity", "radius"}, obstacle);
  const std::string why = "the position part of the demonstration";
  obstacle.position = entry.vector("position", dimensions, why);
  obstacle.velocity = entry.has("velocity") ? FieldVector(entry.vector("velocity", dimensions, why))
                                            : FieldVector(FieldVector::Zero(dimensions));
  obstacle.radius = entry.number("radius", obstacle.radius, Range::non_negative());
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
