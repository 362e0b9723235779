// SPDX-License-Identifier: BSD-3-Clause
// dmp-planner's translators: pure functions between the wire messages and the Planner's inputs and
// outputs (dmpfield/planner/planner.hpp). They know nothing of the bus, the key or the checks
// (common/receiver.hpp does those before them): a message handed to them is valid and sized for
// the arm. Nothing here allocates once the messages' arrays are sized.
//   status -> measurement: read_measurement, for dmpfield.iiwa_status_t and
//             drake.lcmt_iiwa_status alike (the same fields, the same units);
//   planner output -> command: to_velocity_command (dmpfield.iiwa_command_t); Drake's position
//             command integrates the velocities over a status period (drake_commander.hpp);
//   planner output -> PLANNER_STATE: to_planner_state; obstacles -> PLANNER_OBSTACLES:
//             to_planner_obstacles.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "dmpfield/iiwa_command_t.hpp"
#include "dmpfield/obstacles_t.hpp"
#include "dmpfield/planner/planner.hpp"
#include "dmpfield/planner_state_t.hpp"

namespace dmpfield::planner_node {

// The measured joint positions (rad) and estimated velocities (rad/s) of a status with at least
// q.size() joints (iiwa_status_t or drake::lcmt_iiwa_status).
template <class Status>
void read_measurement(const Status& status, Eigen::VectorXd& q, Eigen::VectorXd& dq) {
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    q[j] = status.joint_position_measured[j];
    dq[j] = status.joint_velocity_estimated[j];
  }
}

// A velocity command (rad/s, one per joint of command.num_joints) answering the status of
// status_utime, stamped utime (us). Zero velocities: pass a zero vector.
void to_velocity_command(const Eigen::VectorXd& joint_velocity, std::int64_t utime,
                         std::int64_t status_utime, iiwa_command_t& command);

// The node's counts that PLANNER_STATE carries besides the planner's output.
struct StateCounts {
  long long overruns = 0;
  long long commands_sent = 0;
  long long messages_rejected = 0;
  long long statuses_ignored = 0;
};

// PLANNER_STATE from the planner's output (state.link_clearance sized num_links, the fault
// reserved): utime of the status answered, compute and period_error in s.
void to_planner_state(const PlannerOutput& out, std::int64_t status_utime, double compute,
                      double period_error, const StateCounts& counts, planner_state_t& state);

// PLANNER_OBSTACLES: every obstacle of `set` at `clock` as ADD_OR_UPDATE entries with the true
// radius and the solid (shape code, a box's or capsule's orientation as a unit quaternion,
// half_extents, half_length, a plane's normal; the fields a shape does not use 0, orientation 0
// for spheres and planes), so that each entry passes check_obstacle (message.obstacles holds
// ObstacleSet::kCapacity entries), stamped unix_utime (us).
void to_planner_obstacles(const ObstacleSet& set, double clock, std::int64_t unix_utime,
                          obstacles_t& message);

}  // namespace dmpfield::planner_node
