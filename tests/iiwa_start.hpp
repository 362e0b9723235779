// SPDX-License-Identifier: BSD-3-Clause
// The iiwa 14's first start configuration (docs/iiwa.md): config/sim.yaml's initial_q and the
// start_configuration of the iiwa planner configs, rad, joints 1 to 7.
#pragma once

#include <array>

#include <Eigen/Core>

namespace dmpfield::test {

inline constexpr std::array<double, 7> kIiwaStartQ = {-1.379052, -0.184313, 0.617667, -1.653402,
                                                      -1.535101, -0.764581, 1.168875};

// kIiwaStartQ as an Eigen vector.
inline Eigen::VectorXd start_q() {
  return Eigen::Map<const Eigen::VectorXd>(kIiwaStartQ.data(), kIiwaStartQ.size());
}

}  // namespace dmpfield::test
