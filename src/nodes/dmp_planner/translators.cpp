// SPDX-License-Identifier: BSD-3-Clause
#include "dmp_planner/translators.hpp"

#include "common/obstacle_messages.hpp"
#include "common/planner_state_codes.hpp"

namespace dmpfield::planner_node {
namespace {

void copy_quaternion(const Eigen::Quaterniond& q, double out[4]) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

}  // namespace

void to_velocity_command(const Eigen::VectorXd& joint_velocity, std::int64_t utime,
                         std::int64_t status_utime, iiwa_command_t& command) {
  for (int j = 0; j < command.num_joints; ++j) command.joint_velocity[j] = joint_velocity[j];
  command.utime = utime;
  command.status_utime = status_utime;
}

void to_planner_state(const PlannerOutput& out, std::int64_t status_utime, double compute,
                      double period_error, const StateCounts& counts, planner_state_t& state) {
  state.utime = status_utime;
  state.phase = out.phase;
  state.time = out.time;
  state.state = nodes::state_code(out.state);
  if (state.fault != out.fault) state.fault = out.fault;
  for (int i = 0; i < 3; ++i) {
    state.desired_position[i] = out.desired_position[i];
    state.measured_position[i] = out.measured_position[i];
    state.coupling[i] = out.coupling[i];
  }
  copy_quaternion(out.desired_orientation, state.desired_orientation);
  copy_quaternion(out.measured_orientation, state.measured_orientation);
  for (int i = 0; i < 6; ++i) state.desired_velocity[i] = out.desired_velocity[i];
  state.min_clearance = out.min_clearance;  // kNoObstacle without obstacles
  state.goal_position_error = out.goal_position_error;
  state.goal_orientation_error = out.goal_orientation_error;
  state.num_obstacles = out.num_obstacles;
  state.tick_compute_us = compute * 1e6;
  state.period_error_us = period_error * 1e6;
  state.overruns = counts.overruns;
  state.commands_sent = counts.commands_sent;
  state.messages_rejected = counts.messages_rejected;
  state.arm_clearance = out.arm_clearance;
  state.closest_link = static_cast<std::int8_t>(out.closest_link);
  for (int f = 0; f < state.num_links; ++f) state.link_clearance[f] = out.link_clearance[f];
  state.safety_override = out.safety_override ? 1 : 0;
  state.arm_constraints = out.arm_constraints;
  state.flange_deviation = out.flange_deviation;
  state.statuses_ignored = counts.statuses_ignored;
  state.phase_slowdown = out.phase_slowdown;
}

void to_planner_obstacles(const ObstacleSet& set, double clock, std::int64_t unix_utime,
                          obstacles_t& message) {
  int count = 0;
  for (int slot = 0; slot < ObstacleSet::kCapacity; ++slot) {
    if (!set.active(slot)) continue;
    const Obstacle o = set.at(slot, clock);
    obstacle_t& entry = message.obstacles[count++];
    entry.id = set.id(slot);
    entry.action = obstacle_t::ADD_OR_UPDATE;
    for (int i = 0; i < 3; ++i) {
      entry.position[i] = i < o.position.size() ? o.position[i] : 0.0;
      entry.velocity[i] = i < o.velocity.size() ? o.velocity[i] : 0.0;
    }
    entry.radius = o.radius;
    entry.field = nodes::code_of_field(o.field);
    for (int i = 0; i < 3; ++i) entry.semi_axes[i] = o.semi_axes.size() == 3 ? o.semi_axes[i] : 0.0;
    // The solid (obstacle_t's shape fields): those the shape does not use stay 0, as
    // check_obstacle requires of a message, so PLANNER_OBSTACLES passes the receivers' checks.
    entry.shape = nodes::code_of_shape(o.shape);
    for (double& q : entry.orientation) q = 0.0;
    for (int i = 0; i < 3; ++i) {
      entry.half_extents[i] = o.shape == ShapeKind::kBox ? o.half_extents[i] : 0.0;
      entry.normal[i] = o.shape == ShapeKind::kPlane ? o.normal[i] : 0.0;
    }
    entry.half_length = o.shape == ShapeKind::kCapsule ? o.half_length : 0.0;
    if (o.shape == ShapeKind::kBox || o.shape == ShapeKind::kCapsule) {
      copy_quaternion(Eigen::Quaterniond(o.rotation), entry.orientation);
    }
    entry.lambda_ = o.lambda;
    entry.beta = o.beta;
    entry.eta = o.eta;
    entry.influence = o.influence;
    entry.lifetime = 0.0;
  }
  message.num_obstacles = count;
  message.utime = unix_utime;
}

}  // namespace dmpfield::planner_node
