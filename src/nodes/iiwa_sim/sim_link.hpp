// SPDX-License-Identifier: BSD-3-Clause
// iiwa-sim's side of the arm's protocol, one class per protocol behind SimArmLink, chosen once at
// construction (make_sim_link):
// - dmpfield: IIWA_COMMAND (dmpfield.iiwa_command_t, joint velocities) in, from the one commander
//   followed (common/sender.hpp, released after the watchdog timeout), applied to the simulator
//   as they are; IIWA_STATUS (dmpfield.iiwa_status_t, sim_translators.hpp) out, signed with a key.
// - drake: drake.lcmt_iiwa_command (joint positions) in, servoed by DrakeDriver
//   (drake_driver.hpp); drake.lcmt_iiwa_status out every 5 ms (the physics rate must be a
//   multiple of 200 Hz).
// Both receive through common/receiver.hpp and reject through the node's Rejections
// (sim_rejections.hpp). In lockstep, Lockstep says which command a status awaits.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "common/async_log.hpp"
#include "common/publisher.hpp"
#include "common/receiver.hpp"
#include "dmpfield/config/robot_protocol.hpp"
#include "iiwa_sim/sim_config.hpp"
#include "iiwa_sim/sim_translators.hpp"
#include "sim/arm_model.hpp"
#include "sim/arm_simulator.hpp"

namespace dmpfield::sim {

// Lockstep: after each status the next step waits for the command answering it (its utime);
// other commands are ignored as stale (counted, logged rate-limited). Off (realtime): every valid
// command is taken.
class Lockstep {
 public:
  explicit Lockstep(bool on) : on_(on) {}
  bool on() const { return on_; }
  // A status of `utime` went out (published: false when --drop-status dropped it, which is not
  // waited for).
  void await(std::int64_t utime, bool published) {
    awaited_ = utime;
    answered_ = !published;
  }
  // Whether a valid command answering the status of `utime` is taken; `what` names its utime in
  // the log line ("for status utime", "of utime").
  bool takes(std::int64_t utime, const char* what, nodes::AsyncLog& log);
  void answer() { answered_ = true; }
  bool answered() const { return answered_; }
  std::int64_t awaited() const { return awaited_; }
  long long ignored() const { return ignored_; }
  // No command within the lockstep timeout: counted; true when the line is to be logged.
  bool timed_out() { return nodes::should_log(++timeouts_); }
  long long timeouts() const { return timeouts_; }

 private:
  const bool on_;
  std::int64_t awaited_ = 0;
  bool answered_ = false;
  long long ignored_ = 0;
  long long timeouts_ = 0;
};

// The node's refusal counts (IIWA_STATUS.commands_rejected, obstacles_rejected).
struct SimRefusals {
  nodes::RefusalCount commands;
  nodes::RefusalCount obstacles;
  StatusCounts counts() const { return {commands.value, obstacles.value}; }
};

// What the protocol links share of their node.
struct SimWiring {
  nodes::Publisher& bus;
  nodes::AsyncLog& log;
  nodes::Rejections& rejections;
  SimRefusals& refusals;
  std::string status_channel;
  std::string command_channel;
};

class SimArmLink {
 public:
  virtual ~SimArmLink() = default;
  virtual RobotProtocol protocol() const = 0;
  // Physics steps between status messages.
  virtual int status_every() const = 0;
  // A command's bytes received at receipt_utime (us, Unix): checked, translated and applied to
  // `sim` at `now` (s, the watchdog's clock), or rejected or ignored.
  virtual void receive(const void* data, int size, std::int64_t receipt_utime, ArmSimulator& sim,
                       double now, Lockstep& lockstep) = 0;
  // Before each physics step (Drake's servo sets the velocity targets).
  virtual void before_step(ArmSimulator& /*sim*/, double /*now*/) {}
  // Fills the status of `state`; returns its utime (the answer lockstep awaits).
  virtual std::int64_t fill_status(const SimState& state, const SimRefusals& refusals) = 0;
  // Publishes the status last filled.
  virtual void publish_status() = 0;
};

// The link of `protocol` for the simulator `sim` of `model`. Throws ConfigError when the physics
// rate does not fit Drake's status period, std::invalid_argument for Drake's protocol with a key.
std::unique_ptr<SimArmLink> make_sim_link(RobotProtocol protocol, const SimConfig& config,
                                          const ArmModel& model, const ArmSimulator& sim,
                                          const SimWiring& wiring);

}  // namespace dmpfield::sim
