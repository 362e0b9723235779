// SPDX-License-Identifier: BSD-3-Clause
// The IIWA_STATUS the in-process node tests feed the planner: the 7-joint arm at rest.
#pragma once

#include <cstdint>

#include "dmpfield/iiwa_status_t.hpp"
#include "iiwa_start.hpp"

namespace dmpfield::test {

// The arm at rest at kIiwaStartQ (config/sim.yaml's initial_q) at utime (us; sim_time the same in
// s), zero velocities and torques, not stamped (SenderStamp::stamp) nor signed.
inline iiwa_status_t resting_status(std::int64_t utime) {
  iiwa_status_t status{};
  status.utime = utime;
  status.num_joints = 7;
  status.joint_position_measured.assign(kIiwaStartQ.begin(), kIiwaStartQ.end());
  status.joint_velocity_estimated.assign(7, 0.0);
  status.joint_velocity_commanded.assign(7, 0.0);
  status.joint_torque_measured.assign(7, 0.0);
  status.sim_time = 1e-6 * static_cast<double>(utime);
  return status;
}

}  // namespace dmpfield::test
