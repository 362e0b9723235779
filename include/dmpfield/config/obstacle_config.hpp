// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The `obstacles` section of a configuration: a list of obstacles (spheres, boxes, capsules,
/// planes) and their potential fields (report 3.1-3.9; config/README.md's table is generated from
/// obstacle_schema()).
#pragma once

#include <string>
#include <vector>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/schema.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"

namespace dmpfield {

/// The potential-field keys of an obstacle map: field (dynamic or static, default dynamic),
/// min_distance and the keys of that field only (dynamic: lambda, beta; static: eta, influence);
/// the other field's gains are unknown keys. The one rule for obstacles[] entries and
/// planner.obstacle_defaults. No validate step (the including schema validates the obstacle).
const Schema<Obstacle>& obstacle_field_schema();

/// The keys of one obstacles[] entry: position (required) and velocity, lists of D numbers (D
/// given by the reader), radius, the field keys, and shape (sphere, the default, box, capsule or
/// plane) with the keys of that shape only: half_extents (required) and rpy for a box,
/// half_length and rpy for a capsule (radius > 0 required), normal (required, normalised) for a
/// plane; rpy [roll, pitch, yaw] (rad) is the rotation Rz(yaw) Ry(pitch) Rx(roll), the capsule's
/// axis its local z. A shape other than sphere needs D = 3. A key of another shape is an error
/// with its value ("obstacles[0].normal = [0, 0, 1]: expected no normal with shape: box (a key of
/// shape: plane)"). Validated with Obstacle::validate.
const Schema<Obstacle>& obstacle_schema();

/// Reads one obstacle map with obstacle_schema(); position and velocity (zeros when absent) must
/// have `dimensions` entries (the position DMP's D). Throws ConfigError.
Obstacle parse_obstacle(const ConfigNode& entry, int dimensions);

/// Reads the list (absent or null: none). dimensions = 0 (no position part) with obstacles listed
/// is an error: obstacles act on the position part.
std::vector<Obstacle> parse_obstacles(const ConfigNode& section, int dimensions);

}  // namespace dmpfield
