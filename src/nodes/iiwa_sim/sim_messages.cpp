// SPDX-License-Identifier: BSD-3-Clause
// SimNode (sim_node_impl.hpp): the IIWA_STATUS it publishes (signed with a key), the commands
// (dmpfield and Drake protocols) and the obstacles it receives, each authenticated (with a key)
// and checked before it is applied.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "common/channels.hpp"
#include "common/drake_iiwa.hpp"
#include "common/lcm_loop.hpp"
#include "common/log_rate.hpp"
#include "common/message_auth.hpp"
#include "common/message_checks.hpp"
#include "common/obstacle_messages.hpp"
#include "iiwa_sim/sim_node_impl.hpp"

namespace dmpfield::sim {
namespace {

std::int32_t saturate32(std::int64_t value) {
  return value > INT32_MAX ? INT32_MAX : static_cast<std::int32_t>(value);
}

// The simulator's obstacles as the table apply_obstacles updates (geometry only: the field gains
// do not matter here).
struct ObstacleTable {
  ArmSimulator& sim;
  ObstacleUpdate update(int id, const Obstacle& obstacle, double lifetime, double now) {
    return sim.add_or_update_obstacle(id, obstacle, lifetime, now);
  }
  void remove(int id) { sim.remove_obstacle(id); }
  std::string refusal(ObstacleUpdate update) const { return sim.refusal(update); }
};

// The log's name for a refused entry of an OBSTACLES message.
constexpr const char* kObstacleEntries = "OBSTACLES entry";

}  // namespace

bool SimNode::drop_this_status() {
  if (options_.drop_status > 0.0 && uniform_(random_) < options_.drop_status) {
    ++statuses_dropped_;
    return true;
  }
  return false;
}

bool SimNode::publish_status() {
  if (drake_) return publish_drake_status();
  const SimState& state = sim_->state();
  status_.utime = std::llround(state.sim_time * 1e6);
  for (int j = 0; j < sim_->num_joints(); ++j) {
    status_.joint_position_measured[j] = state.q(j);
    status_.joint_velocity_estimated[j] = state.qd(j);
    status_.joint_velocity_commanded[j] = state.qd_target(j);
    status_.joint_torque_measured[j] = state.tau(j);
  }
  status_.command_utime = state.command_utime;
  status_.watchdog_engaged = state.watchdog_engaged;
  status_.joints_at_limit = state.joints_at_limit;
  status_.num_contacts = state.num_contacts;
  status_.contacts_total = saturate32(state.contacts_total);
  status_.commands_rejected = saturate32(commands_rejected_.value);
  status_.num_obstacles = state.num_obstacles;
  status_.obstacles_rejected = saturate32(obstacles_rejected_.value);
  status_.sim_time = state.sim_time;
  status_.flange_clearance = state.tip_clearance;  // kNoObstacle without obstacles
  status_.arm_clearance = state.arm_clearance;
  status_.contact_links = state.contact_links;
  if (status_.fault != state.fault) status_.fault = state.fault;  // allocates only on a fault
  if (drop_this_status()) return false;
  bus_.publish(status_channel_.c_str(), status_, status_buffer_);
  return true;
}

void SimNode::on_command(const lcm::ReceiveBuffer* buffer, const std::string&) {
  const iiwa_command_t* command = command_in_.receive(
      buffer->data, static_cast<int>(buffer->data_size), nodes::arrival_utime(buffer));
  if (command == nullptr) return;
  const nodes::SourceVerdict source =
      commander_.accept(command->sender_id, command->sequence, now());
  if (source != nodes::SourceVerdict::kAccepted) {
    command_in_.reject_source(kCommandOtherSender, source, commander_);
    return;
  }
  if (options_.lockstep && command->status_utime != awaited_utime_) {
    if (nodes::should_log(++stale_commands_)) {
      log_.print(stderr,
                 "iiwa-sim: lockstep: ignored a command for status utime %lld while "
                 "waiting for %lld (%lld ignored so far)\n",
                 static_cast<long long>(command->status_utime),
                 static_cast<long long>(awaited_utime_), stale_commands_);
    }
    return;
  }
  const CommandOutcome outcome =
      sim_->command_velocities(command->joint_velocity.data(), command->status_utime, now());
  answered_ = true;
  if (outcome.clamped_joints > 0 && nodes::should_log(++commands_clamped_)) {
    log_.print(stderr,
               "iiwa-sim: clamped %d joint velocities of a command to their limits (%lld "
               "commands clamped so far)\n",
               outcome.clamped_joints, commands_clamped_);
  }
  if (outcome.resumed) {
    log_.print(stderr, "iiwa-sim: watchdog: commands resumed at t = %.3f s\n",
               sim_->state().sim_time);
  }
}

void SimNode::subscribe_drake(int n) {
  drake_status_.num_joints = n;
  for (std::vector<double>* array : nodes::drake_status_arrays(drake_status_)) array->resize(n);
  drake_status_buffer_.resize(drake_status_.getEncodedSize());
  drake_command_in_.message().joint_position.reserve(n);
  drake_command_in_.message().joint_torque.reserve(n);
  lcm_.subscribe(options_.command_channel, &SimNode::on_drake_command, this);
}

void SimNode::drive_drake() {
  const Eigen::VectorXd& v = drake_->velocity_targets(sim_->state().q);
  sim_->command_velocities(v.data(), drake_command_utime_, now());
}

bool SimNode::publish_drake_status() {
  const SimState& state = sim_->state();
  drake_status_.utime = std::llround(state.sim_time * 1e6);
  status_.utime = drake_status_.utime;  // the lockstep loop awaits the answer to this utime
  drake_->fill_status(state, drake_status_);
  if (drop_this_status()) return false;
  bus_.publish(status_channel_.c_str(), drake_status_, drake_status_buffer_);
  return true;
}

void SimNode::on_drake_command(const lcm::ReceiveBuffer* buffer, const std::string&) {
  const ::drake::lcmt_iiwa_command* command =
      drake_command_in_.receive(buffer->data, static_cast<int>(buffer->data_size), 0);
  if (command == nullptr) return;
  if (options_.lockstep && command->utime != awaited_utime_) {
    if (nodes::should_log(++stale_commands_)) {
      log_.print(stderr,
                 "iiwa-sim: lockstep: ignored a command of utime %lld while waiting for %lld "
                 "(%lld ignored so far)\n",
                 static_cast<long long>(command->utime), static_cast<long long>(awaited_utime_),
                 stale_commands_);
    }
    return;
  }
  const int clamped = drake_->accept(command->joint_position.data());
  drake_command_utime_ = command->utime;
  answered_ = true;
  if (clamped > 0 && nodes::should_log(++commands_clamped_)) {
    log_.print(stderr,
               "iiwa-sim: clamped %d joint positions of a command to the joint limits minus "
               "1 degree (%lld commands clamped so far)\n",
               clamped, commands_clamped_);
  }
}

void SimNode::on_obstacles(const lcm::ReceiveBuffer* buffer, const std::string&) {
  const std::int64_t receipt = nodes::arrival_utime(buffer);
  const obstacles_t* message =
      obstacles_in_.receive(buffer->data, static_cast<int>(buffer->data_size), receipt);
  if (message == nullptr) return;
  ObstacleTable table{*sim_};
  nodes::apply_obstacles(*message, receipt, now(), Obstacle{}, bounds_, table, owners_,
                         [this, message](nodes::ObstacleRefusal refusal, auto reason) {
                           rejections_.reject(kObstacleEntries, obstacle_kind(refusal),
                                              message->sender_id, obstacles_rejected_, reason);
                         });
}

}  // namespace dmpfield::sim
