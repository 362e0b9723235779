// SPDX-License-Identifier: BSD-3-Clause
// Parameters of the ODE arm simulator (ArmSimulator, arm_simulator.hpp): Eigen only, so that the
// simulator's configuration (sim_config.hpp) holds them without ODE's headers.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "dmpfield/coupling/shapes.hpp"

namespace dmpfield::sim {

enum class Stepper { kStep, kQuickStep };  // ODE's dWorldStep or dWorldQuickStep

struct SimParameters {
  double dt = 1e-3;                // s, physics step
  Eigen::VectorXd initial_q;       // rad, size N, within the joint limits
  double watchdog_timeout = 0.05;  // s
  bool collision_response = true;
  double contact_friction = 0.5;   // Coulomb friction coefficient
  double contact_stiffness = 1e5;  // N/m, contact spring (ODE soft ERP and CFM)
  double contact_damping = 1e3;    // N s/m, contact damper
  Stepper stepper = Stepper::kStep;
  // Fixed obstacles of the physics (the table the arm stands on, sim.yaml's `table` and
  // `fixtures`): m, world frame, each Shape::is_valid() and within the bounds of obstacles
  // (arm_simulator.hpp), at most ArmSimulator::kMaxFixtures. Their contacts are counted like an
  // obstacle's; they are not in the obstacle count or the clearances.
  std::vector<Shape> fixtures;
};

}  // namespace dmpfield::sim
