// SPDX-License-Identifier: BSD-3-Clause
// Shared set-up of the simulator tests: the repository's iiwa 14 model and default parameters,
// stepping and spheres.
#pragma once

#include <cstdlib>
#include <string>

#include <Eigen/Core>

#include "iiwa_start.hpp"
#include "sim/arm_model.hpp"
#include "sim/arm_simulator.hpp"
#include "test_support.hpp"

namespace dmpfield::test {

inline const sim::ArmModel& iiwa_model() {
  static const sim::ArmModel model =
      sim::load_arm_model(repo_path("config/robots/iiwa14.urdf"), "iiwa_link_0", "iiwa_link_ee");
  return model;
}

inline sim::SimParameters default_parameters() {
  sim::SimParameters parameters;
  parameters.dt = 1e-3;
  parameters.initial_q = start_q();
  return parameters;
}

// A point on the arm at start_q(): the origin of iiwa_link_4 (m, world frame).
inline Eigen::Vector3d link4_origin() { return Eigen::Vector3d(-0.014669, 0.075563, 0.772886); }

// Steps n times, commanding v before every step (sim time as the clock).
inline void run(sim::ArmSimulator& sim, const Eigen::VectorXd& v, int n) {
  for (int i = 0; i < n; ++i) {
    sim.command_velocities(v.data(), sim.state().steps, sim.state().sim_time);
    sim.step(sim.state().sim_time);
  }
}

// Steps n times without a command.
inline void idle(sim::ArmSimulator& sim, int n) {
  for (int i = 0; i < n; ++i) sim.step(sim.state().sim_time);
}

// A sphere at rest (m, world frame).
inline Obstacle sphere(const Eigen::Vector3d& position, double radius) {
  Obstacle obstacle;
  obstacle.position = position;
  obstacle.velocity = Eigen::Vector3d::Zero();
  obstacle.radius = radius;
  return obstacle;
}

}  // namespace dmpfield::test
