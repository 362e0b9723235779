/// @file
/// Configuration of the bounds the nodes hold obstacles and goals to
/// (coupling/obstacle_bounds.hpp): the `obstacle_bounds` and `goal_workspace` maps of the planner's
/// and the simulator's files (config/README.md, config/sim.yaml), and the check of configured
/// obstacles against them.
#pragma once

#include <string>
#include <vector>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/coupling/obstacle_bounds.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"

namespace dmpfield {

/// A box {min: [x, y, z], max: [x, y, z]} (m) over `defaults`; min must be below max on every
/// axis. Throws ConfigError naming the key.
WorkspaceBox parse_workspace_box(const ConfigNode& section, const WorkspaceBox& defaults = {});

/// An obstacle_bounds map {max_radius, workspace_min, workspace_max, max_speed} over the defaults
/// (ObstacleBounds{}). Throws ConfigError naming the key.
ObstacleBounds parse_obstacle_bounds(const ConfigNode& section);

/// Checks configured obstacles (parsed from the `obstacles` list `list`, in its order, 3-D)
/// against bounds: a radius above max_radius, a centre outside the box or a speed above
/// max_speed throws ConfigError naming the file, the entry's key (obstacles[1].radius), its value
/// and the bound, and `bounds_key` (where the bounds are configured).
void check_configured_obstacles(const ConfigNode& list, const std::vector<Obstacle>& obstacles,
                                const ObstacleBounds& bounds, const std::string& bounds_key);

}  // namespace dmpfield
