// Shared set-up of the simulator tests: the repository's iiwa 14 model and default parameters.
#pragma once

#include <cstdlib>
#include <string>

#include <Eigen/Core>

#include "iiwa_sim/arm_model.hpp"
#include "iiwa_sim/arm_simulator.hpp"
#include "iiwa_start.hpp"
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

}  // namespace dmpfield::test
