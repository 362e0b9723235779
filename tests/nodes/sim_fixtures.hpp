// Shared set-up of the simulator tests: the repository's iiwa 14 model and default parameters.
#pragma once

#include <cstdlib>
#include <string>

#include <Eigen/Core>

#include "iiwa_sim/arm_model.hpp"
#include "iiwa_sim/arm_simulator.hpp"
#include "test_support.hpp"

namespace dmpfield::test {

inline std::string repo_root() {
  const char* root = std::getenv("DMPFIELD_ROOT");
  assert_non_null(root);
  return root;
}

inline const sim::ArmModel& iiwa_model() {
  static const sim::ArmModel model = sim::load_arm_model(repo_root() + "/config/robots/iiwa14.urdf",
                                                         "iiwa_link_0", "iiwa_link_ee");
  return model;
}

// The first start configuration of docs/iiwa.md (config/sim.yaml's initial_q), rad.
inline Eigen::VectorXd start_q() {
  Eigen::VectorXd q(7);
  q << -1.379052, -0.184313, 0.617667, -1.653402, -1.535101, -0.764581, 1.168875;
  return q;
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
