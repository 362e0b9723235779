// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Configuration of the bounds the nodes hold obstacles and goals to
/// (coupling/obstacle_bounds.hpp): the schemas of the `obstacle_bounds` and `goal_workspace` maps
/// (planner.obstacle_bounds, planner.goal_workspace, `obstacle_bounds` of sim.yaml; declared once
/// here, config/README.md's tables are generated from them), and the check of configured
/// obstacles against the bounds.
#pragma once

#include <string>
#include <vector>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/schema.hpp"
#include "dmpfield/coupling/obstacle_bounds.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"

namespace dmpfield {

/// The keys of an obstacle_bounds map: max_radius (m, > 0), workspace_min and workspace_max (m,
/// world frame, 3 numbers each, min below max on every axis), max_speed (m/s, > 0); every key
/// optional, defaults ObstacleBounds{}. Built once, lives as long as the program.
const Schema<ObstacleBounds>& obstacle_bounds_schema();

/// The keys of a box map {min: [x, y, z], max: [x, y, z]} (m, world frame; min below max on every
/// axis), defaults WorkspaceBox{}. Built once, lives as long as the program.
const Schema<WorkspaceBox>& workspace_box_schema();

/// Checks configured obstacles (parsed from the `obstacles` list `list`, in its order, 3-D)
/// against bounds: a radius above max_radius, a box or capsule reaching farther than max_radius
/// from its centre (|half_extents| + radius, half_length + radius; a plane's extent is its
/// offset, the radius), a centre (a plane's point) outside the box or a speed above
/// max_speed throws ConfigError naming the file, the entry's key (obstacles[1].radius), its value
/// and the bound, and `bounds_key` (where the bounds are configured). An undefined list passes.
void check_configured_obstacles(const ConfigNode& list, const std::vector<Obstacle>& obstacles,
                                const ObstacleBounds& bounds, const std::string& bounds_key);

}  // namespace dmpfield
