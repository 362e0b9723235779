// Configuration of iiwa-sim, read from a YAML file with ConfigNode (config/sim.yaml documents every
// key). Unknown keys, missing files and bad values throw dmpfield::ConfigError, one line naming the
// file, the key, the value and what was expected.
#pragma once

#include <string>
#include <vector>

#include "dmpfield/config/config_node.hpp"

namespace dmpfield::nodes {

enum class Stepper { kStep, kQuickStep };  // ODE's dWorldStep or dWorldQuickStep

struct SimConfig {
  std::string source;  // the configuration file, for messages
  std::string urdf;    // resolved path of the robot's URDF
  std::string base_link = "iiwa_link_0";
  std::string tip_link = "iiwa_link_ee";
  std::vector<double> initial_q = {-1.379052, -0.184313, 0.617667, -1.653402,
                                   -1.535101, -0.764581, 1.168875};  // rad
  double physics_rate = 1000.0;    // Hz, fixed physics step 1 / physics_rate
  int status_every_n_steps = 1;    // IIWA_STATUS after every n-th step
  double watchdog_timeout = 0.05;  // s (sim time in lockstep, wall time in realtime)
  double lockstep_timeout = 1.0;   // s of wall time to wait for a command in lockstep
  bool collision_response = true;  // false: contacts are counted but do not push the arm
  double contact_friction = 0.5;   // Coulomb friction coefficient of arm-obstacle contacts
  double contact_stiffness = 1e5;  // N/m, spring of the (soft) arm-obstacle contacts
  double contact_damping = 1e3;    // N s/m, damper of the arm-obstacle contacts
  Stepper stepper = Stepper::kStep;
};

// Reads the top level of a simulator configuration. A relative `urdf` path is looked up first in
// the folder of root's file, then in repo_root (skipped when empty). The sizes of initial_q and
// the joint limits are checked against the URDF by the simulator, not here.
SimConfig parse_sim_config(const ConfigNode& root, const std::string& repo_root);

// Reads and parses the file at path.
SimConfig load_sim_config(const std::string& path, const std::string& repo_root);

}  // namespace dmpfield::nodes
