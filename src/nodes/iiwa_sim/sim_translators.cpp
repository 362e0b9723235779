// SPDX-License-Identifier: BSD-3-Clause
#include "iiwa_sim/sim_translators.hpp"

#include <cmath>
#include <cstdint>

namespace dmpfield::sim {
namespace {

std::int32_t saturate32(std::int64_t value) {
  return value > INT32_MAX ? INT32_MAX : static_cast<std::int32_t>(value);
}

}  // namespace

std::int64_t status_utime(const SimState& state) { return std::llround(state.sim_time * 1e6); }

void to_iiwa_status(const SimState& state, const StatusCounts& counts, iiwa_status_t& status) {
  status.utime = status_utime(state);
  for (int j = 0; j < status.num_joints; ++j) {
    status.joint_position_measured[j] = state.q(j);
    status.joint_velocity_estimated[j] = state.qd(j);
    status.joint_velocity_commanded[j] = state.qd_target(j);
    status.joint_torque_measured[j] = state.tau(j);
  }
  status.command_utime = state.command_utime;
  status.watchdog_engaged = state.watchdog_engaged;
  status.joints_at_limit = state.joints_at_limit;
  status.num_contacts = state.num_contacts;
  status.contacts_total = saturate32(state.contacts_total);
  status.commands_rejected = saturate32(counts.commands_rejected);
  status.num_obstacles = state.num_obstacles;
  status.obstacles_rejected = saturate32(counts.obstacles_rejected);
  status.sim_time = state.sim_time;
  status.flange_clearance = state.tip_clearance;  // kNoObstacle without obstacles
  status.arm_clearance = state.arm_clearance;
  status.contact_links = state.contact_links;
  if (status.fault != state.fault) status.fault = state.fault;  // allocates only on a fault
}

}  // namespace dmpfield::sim
