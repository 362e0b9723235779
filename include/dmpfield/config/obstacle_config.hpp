/// @file
/// The `obstacles` section of a configuration: a list of spherical obstacles and their potential
/// fields (report 3.1-3.9; config/README.md documents every key).
#pragma once

#include <string>
#include <vector>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"

namespace dmpfield {

// Reads the potential-field keys of an obstacle map into obstacle: field (dynamic or static,
// default dynamic), min_distance and the keys of that field only (dynamic: lambda, beta; static:
// eta, influence); absent keys keep obstacle's values. The keys in `others` are allowed too (the
// caller reads them); any other key, such as the other field's gains, is an error. The one rule
// for obstacles[] entries and planner.obstacle_defaults.
void parse_field(const ConfigNode& map, const std::vector<std::string>& others, Obstacle& obstacle);

// Reads one obstacle map: position (required), velocity, radius, min_distance, field (dynamic or
// static), and the keys of that field only (dynamic: lambda, beta; static: eta, influence).
// position and velocity must have `dimensions` entries (the position DMP's D). Validated with
// Obstacle::validate. Throws ConfigError.
Obstacle parse_obstacle(const ConfigNode& entry, int dimensions);

// Reads the list (absent or null: none). dimensions = 0 (no position part) with obstacles listed
// is an error: obstacles act on the position part.
std::vector<Obstacle> parse_obstacles(const ConfigNode& section, int dimensions);

}  // namespace dmpfield
