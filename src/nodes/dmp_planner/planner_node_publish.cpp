// SPDX-License-Identifier: BSD-3-Clause
// PlannerNode: what it publishes besides the command of a tick: PLANNER_STATE, the zero
// command on stop, PLANNER_OBSTACLES, and the progress lines of the log.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/channels.hpp"
#include "common/planner_state_codes.hpp"
#include "dmp_planner/planner_node.hpp"
#include "dmp_planner/planner_node_impl.hpp"

namespace dmpfield::planner_node {
namespace {

void copy_quaternion(const Eigen::Quaterniond& q, double out[4]) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

}  // namespace

void PlannerNode::report(const PlannerOutput& out, double compute, double period_error) {
  worst_period_error_ = std::max(worst_period_error_, std::fabs(period_error));
  worst_compute_ = std::max(worst_compute_, compute);
  if (out.state != last_state_) {
    if (out.state == PlannerState::kDone) {
      // The run's result, at the tick it is done (what follows is the arm at rest until stopped).
      log_.print(stdout,
                 "dmp-planner: t = %.3f s: %s -> done (goal %.9g m %.9g rad, %lld commands)\n",
                 planner_.clock(), to_string(last_state_), out.goal_position_error,
                 out.goal_orientation_error, commands_sent_);
    } else {
      log_.print(stdout, "dmp-planner: t = %.3f s: %s -> %s%s%s\n", planner_.clock(),
                 to_string(last_state_), to_string(out.state), out.fault[0] != '\0' ? ": " : "",
                 out.fault);
    }
    last_state_ = out.state;
  }
  const auto second = static_cast<long long>(std::floor(planner_.clock()));
  if (second > last_report_second_) {
    last_report_second_ = second;
    log_.print(stdout,
               "dmp-planner: t = %.1f s %s phase %.3f, goal %.4f m %.4f rad, clearance %.3f m, "
               "arm %.3f m (link %d)%s, tick %.1f us (max %.1f), |period error| max %.1f us, "
               "overruns %lld\n",
               planner_.clock(), to_string(out.state), out.phase, out.goal_position_error,
               out.goal_orientation_error, out.min_clearance, out.arm_clearance, out.closest_link,
               out.safety_override ? ", safety override" : "", compute * 1e6, worst_compute_ * 1e6,
               worst_period_error_ * 1e6, overruns_);
    worst_period_error_ = 0.0;
    worst_compute_ = 0.0;
    if (goals_taken_ > goals_logged_) log_goals("latest of the goals taken", false);
    if (rejections_.kinds().summary_due(planner_.clock())) {
      char counts[768];
      log_.print(stderr,
                 "dmp-planner: t = %.1f s: rejected so far: %s (%lld messages rejected, %lld "
                 "statuses ignored)\n",
                 planner_.clock(), rejections_.kinds().summary(counts, sizeof(counts)),
                 rejected_.value, ignored_.value);
    }
  }
}

void PlannerNode::publish_state(double compute, double period_error) {
  const PlannerOutput& out = planner_.output();
  state_.utime = status_utime_;
  state_.phase = out.phase;
  state_.time = out.time;
  state_.state = nodes::state_code(out.state);
  if (state_.fault != out.fault) state_.fault = out.fault;
  for (int i = 0; i < 3; ++i) {
    state_.desired_position[i] = out.desired_position[i];
    state_.measured_position[i] = out.measured_position[i];
    state_.coupling[i] = out.coupling[i];
  }
  copy_quaternion(out.desired_orientation, state_.desired_orientation);
  copy_quaternion(out.measured_orientation, state_.measured_orientation);
  for (int i = 0; i < 6; ++i) state_.desired_velocity[i] = out.desired_velocity[i];
  state_.min_clearance = out.min_clearance;  // kNoObstacle without obstacles
  state_.goal_position_error = out.goal_position_error;
  state_.goal_orientation_error = out.goal_orientation_error;
  state_.num_obstacles = out.num_obstacles;
  state_.tick_compute_us = compute * 1e6;
  state_.period_error_us = period_error * 1e6;
  state_.overruns = overruns_;
  state_.commands_sent = commands_sent_;
  state_.messages_rejected = rejected_.value;
  state_.arm_clearance = out.arm_clearance;
  state_.closest_link = static_cast<std::int8_t>(out.closest_link);
  for (int f = 0; f < state_.num_links; ++f) {
    state_.link_clearance[f] = out.link_clearance[f];
  }
  state_.safety_override = out.safety_override ? 1 : 0;
  state_.arm_constraints = out.arm_constraints;
  state_.flange_deviation = out.flange_deviation;
  state_.statuses_ignored = ignored_.value;
  state_.phase_slowdown = out.phase_slowdown;
  bus_.publish(nodes::kPlannerStateChannel, state_, state_buffer_);
}

void PlannerNode::send_zero_command(double now) {
  if (protocol_ == RobotProtocol::kDrake) {
    if (!drake_commander_.started()) return;  // nothing was commanded: the arm holds anyway
    for (int j = 0; j < n_; ++j)
      drake_command_.joint_position[j] = drake_commander_.last_command()[j];
    drake_command_.utime = status_utime_;
    bus_.publish(link_.command_channel.c_str(), drake_command_, drake_command_buffer_);
    return;
  }
  for (int j = 0; j < n_; ++j) command_.joint_velocity[j] = 0.0;
  command_.utime = std::llround((now - clock_origin_) * 1e6);
  command_.status_utime = status_utime_;
  bus_.publish(link_.command_channel.c_str(), command_, command_buffer_);
}

void PlannerNode::publish_obstacles(std::int64_t unix_utime) {
  const ObstacleSet& set = planner_.obstacles();
  int count = 0;
  for (int slot = 0; slot < ObstacleSet::kCapacity; ++slot) {
    if (!set.active(slot)) continue;
    const Obstacle o = set.at(slot, planner_.clock());
    obstacle_t& entry = planner_obstacles_.obstacles[count++];
    entry.id = set.id(slot);
    entry.action = obstacle_t::ADD_OR_UPDATE;
    for (int i = 0; i < 3; ++i) {
      entry.position[i] = i < o.position.size() ? o.position[i] : 0.0;
      entry.velocity[i] = i < o.velocity.size() ? o.velocity[i] : 0.0;
    }
    entry.radius = o.radius;
    entry.field = nodes::code_of_field(o.field);
    for (int i = 0; i < 3; ++i) {
      entry.semi_axes[i] = o.semi_axes.size() == 3 ? o.semi_axes[i] : 0.0;
    }
    entry.lambda_ = o.lambda;
    entry.beta = o.beta;
    entry.eta = o.eta;
    entry.influence = o.influence;
    entry.lifetime = 0.0;
  }
  planner_obstacles_.num_obstacles = count;
  planner_obstacles_.utime = unix_utime;
  bus_.publish(nodes::kPlannerObstaclesChannel, planner_obstacles_, planner_obstacles_buffer_);
}

}  // namespace dmpfield::planner_node
