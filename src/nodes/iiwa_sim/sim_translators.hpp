// SPDX-License-Identifier: BSD-3-Clause
// iiwa-sim's translators: pure functions from the simulator's state (sim/arm_simulator.hpp) to
// the status messages, the reverse of dmp-planner's (dmp_planner/translators.hpp). The commands'
// direction needs no function of its own: a dmpfield command's joint velocities go to
// ArmSimulator::command_velocities as they are, and a Drake command's positions to DrakeDriver
// (drake_driver.hpp), which also fills Drake's status. Nothing here allocates once the messages'
// arrays are sized (num_joints), except status.fault on a fault.
#pragma once

#include <cstdint>

#include "dmpfield/iiwa_status_t.hpp"
#include "sim/arm_simulator.hpp"

namespace dmpfield::sim {

// A status's utime: the sim time in microseconds (both protocols).
std::int64_t status_utime(const SimState& state);

// The node's refusal counts the dmpfield status carries.
struct StatusCounts {
  long long commands_rejected = 0;
  long long obstacles_rejected = 0;
};

// IIWA_STATUS (dmpfield) from the simulator's state; sender_id and sequence are the publisher's.
void to_iiwa_status(const SimState& state, const StatusCounts& counts, iiwa_status_t& status);

}  // namespace dmpfield::sim
