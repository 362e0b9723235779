// SPDX-License-Identifier: BSD-3-Clause
// Configuration of iiwa-sim, read from a YAML file with ConfigNode (config/README.md's `iiwa-sim`
// table is generated from sim_schema()). Unknown keys, missing files and bad values throw
// dmpfield::ConfigError, one line naming the file, the key, the value and what was expected.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/schema.hpp"
#include "dmpfield/coupling/obstacle_bounds.hpp"
#include "dmpfield/coupling/shapes.hpp"
#include "sim/sim_parameters.hpp"

namespace dmpfield::sim {

// The simulator's parameters with the configuration's defaults: initial_q is the iiwa's start
// pose (rad), the rest SimParameters' defaults.
SimParameters default_sim_parameters();

// One fixed obstacle of the physics (`table`, `fixtures[i]`): the keys of config/README.md's
// `table` table, read by fixture_schema(). m, rad, world frame.
struct FixtureConfig {
  ShapeKind shape = ShapeKind::kPlane;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // centre; a plane's point
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();       // plane, outward (normalised)
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  // box, each > 0
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  // box, capsule: R = Rz(yaw) Ry(pitch) Rx(roll)
  double radius = 0.0;       // sphere, capsule (> 0); box rounding, plane offset
  double half_length = 0.0;  // capsule
  bool given = false;        // the map was in the file
};

// The solid of a fixture (coupling/shapes.hpp).
Shape fixture_shape(const FixtureConfig& fixture);

struct SimConfig {
  std::string source;  // the configuration file, for messages
  std::string urdf;    // resolved path of the robot's URDF
  std::string base_link = "iiwa_link_0";
  std::string tip_link = "iiwa_link_ee";
  double physics_rate = 1000.0;   // Hz, fixed physics step physics.dt = 1 / physics_rate
  int status_every_n_steps = 1;   // IIWA_STATUS after every n-th step
  double lockstep_timeout = 1.0;  // s of wall time to wait for a command in lockstep
  // The shared key file (docs/security.md, "Who may command the arm"), resolved against the
  // configuration's folder; empty: none. iiwa-sim reads it at start (--key overrides it).
  std::string key_file;
  // What ArmSimulator takes: initial_q, watchdog_timeout (s; sim time in lockstep, wall time in
  // realtime), collision_response (false: contacts are counted but do not push the arm),
  // contact_friction, contact_stiffness, contact_damping, stepper; dt from physics_rate.
  SimParameters physics = default_sim_parameters();
  // What live and configured (--obstacles) obstacles must lie in (`obstacle_bounds`; the planner's
  // planner.obstacle_bounds should be the same).
  ObstacleBounds obstacle_bounds;
  // The table the arm stands on and more fixed obstacles (walls, shelves): physics.fixtures gets
  // their shapes, the table first. Absent: none. config/sim.yaml's table is the plane z = 0.
  FixtureConfig table;
  std::vector<FixtureConfig> fixtures;
};

// The keys of a simulator configuration, declared once: the allowed-key check, the parsing, the
// defaults (a default-constructed SimConfig) and config/README.md's `iiwa-sim` table.
const Schema<SimConfig>& sim_schema();
// Its tables (`iiwa-sim --print-schema`): "top", "obstacle_bounds", "table" (also the keys of
// each `fixtures` entry).
std::vector<TableDoc> sim_schema_tables();

// Reads the top level of a simulator configuration with sim_schema(). A relative `urdf` path is
// looked up first in the folder of root's file, then in repo_root (skipped when empty). The sizes
// of initial_q and the joint limits are checked against the URDF by the simulator, not here.
SimConfig parse_sim_config(const ConfigNode& root, const std::string& repo_root);

// Reads and parses the file at path.
SimConfig load_sim_config(const std::string& path, const std::string& repo_root);

}  // namespace dmpfield::sim
