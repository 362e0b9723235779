// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Configuration of the DMP planner: the shared dmp, demo and obstacles sections plus `planner`
/// (config/README.md's tables are generated from the schemas declared here), read from YAML into
/// the planner's plain types, and the robot's chain read once from the URDF. The planner library
/// itself reads no file.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/demo_config.hpp"
#include "dmpfield/config/dmp_config.hpp"
#include "dmpfield/config/model_file.hpp"
#include "dmpfield/config/robot_protocol.hpp"
#include "dmpfield/config/schema.hpp"
#include "dmpfield/coupling/obstacle_bounds.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"
#include "dmpfield/planner/planner.hpp"
#include "dmpfield/planner/planner_dmp.hpp"
#include "dmpfield/planner/planner_settings.hpp"

namespace dmpfield {

/// The largest URDF file the planner configuration reads (bytes).
inline constexpr std::uintmax_t kMaxUrdfFileBytes = std::uintmax_t{16} << 20;

/// A planner experiment as read from its file. Copies share the chain.
/// The `planner` section as dmp-planner reads it: the Planner's settings, and what only the node
/// uses, which the Planner never sees (it takes the PlannerSettings part).
struct PlannerNodeSettings : PlannerSettings {
  /// The messages dmp-planner speaks with the arm.
  RobotProtocol protocol = RobotProtocol::kDmpfield;
  /// The shared key file dmp-planner signs and checks its messages with (docs/security.md, "Who may
  /// command the arm"), resolved like urdf; empty: no key.
  std::string key_file;
  /// What dmp-planner holds obstacles (live and configured) to. m, m/s, world frame.
  ObstacleBounds obstacle_bounds;
  /// The box (m, world frame) dmp-planner holds PLANNER_GOAL positions to.
  WorkspaceBox goal_workspace;
};

struct PlannerConfig {
  DmpConfig dmp;                    ///< the `dmp` section
  Demonstration demo;               ///< the `demo` section, generated or loaded
  std::vector<Obstacle> obstacles;  ///< permanent, 3-D (world frame, m)
  PlannerNodeSettings planner;      ///< the `planner` section
  /// The chain planner.base_link -> planner.frame of planner.urdf, parsed once by the loader;
  /// null in a default-constructed PlannerConfig.
  std::shared_ptr<const SerialChain> chain;
  /// The learned DMP of `dmp.model`, null when the DMP is learned from `demo` (then `demo` holds
  /// the model's demonstration and `dmp.parameters` its parameters).
  std::shared_ptr<const DmpModel> model;
};

/// Reads a planner configuration file: top-level keys dmp, demo, planner and obstacles. Reads the
/// URDF (at most kMaxUrdfFileBytes) once, into PlannerConfig::chain, checking that it holds the
/// chain planner.base_link -> planner.frame. Checks that the demonstration fits the mode (pose:
/// 3-D position and orientation; position: 3-D; joint: one dimension per joint is checked when
/// the DMP is learned). Throws ConfigError naming file, key, value and expectation.
PlannerConfig load_planner_config(const std::string& path);
/// The same for a parsed document (`root` names its file in the errors).
PlannerConfig parse_planner_config(const ConfigNode& root);

/// The keys of the `planner` section (with planner.arm_avoidance and planner.obstacle_defaults as
/// nested sections); the table `planner` of config/README.md is generated from it.
const Schema<PlannerNodeSettings>& planner_schema();

/// The tables of every key of a planner file (`dmp-planner --print-schema`, config/README.md):
/// top, dmp, demo (and one per type), obstacles, planner, planner.obstacle_defaults,
/// planner.arm_avoidance.
std::vector<TableDoc> planner_schema_tables();

/// Learns config's DMP (learn_planner_dmp, for config.chain's joints), or takes config.model's
/// without learning. Throws
/// std::invalid_argument when the demonstration does not fit the mode or the chain, or when
/// config has no chain.
PlannerDmp learn_planner_dmp(const PlannerConfig& config);

/// Learns the DMP and builds the Planner on a copy of config.chain with config's settings and
/// permanent obstacles; reads no file. Throws std::invalid_argument as learn_planner_dmp and the
/// Planner's constructor do.
Planner make_planner(const PlannerConfig& config);

}  // namespace dmpfield
