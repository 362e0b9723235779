// SPDX-License-Identifier: BSD-3-Clause
// The two SimArmLinks (sim_link.hpp) and Lockstep.
#include "iiwa_sim/sim_link.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "common/drake_iiwa.hpp"
#include "common/log_rate.hpp"
#include "common/message_auth.hpp"
#include "common/sender.hpp"
#include "dmpfield/config/config_node.hpp"
#include "dmpfield/iiwa_command_t.hpp"
#include "dmpfield/iiwa_status_t.hpp"
#include "drake/lcmt_iiwa_command.hpp"
#include "drake/lcmt_iiwa_status.hpp"
#include "iiwa_sim/drake_driver.hpp"
#include "iiwa_sim/sim_rejections.hpp"

namespace dmpfield::sim {

bool Lockstep::takes(std::int64_t utime, const char* what, nodes::AsyncLog& log) {
  if (!on_ || utime == awaited_) return true;
  if (nodes::should_log(++ignored_)) {
    log.print(stderr,
              "iiwa-sim: lockstep: ignored a command %s %lld while waiting for %lld (%lld "
              "ignored so far)\n",
              what, static_cast<long long>(utime), static_cast<long long>(awaited_), ignored_);
  }
  return false;
}

namespace {

// What both links have: the command's receiver, the status going out, the status period.
template <class Command, class Status>
class SimLinkBase : public SimArmLink {
 public:
  SimLinkBase(const SimWiring& wiring, int status_every,
              std::shared_ptr<const nodes::MessageKey> key, int joints)
      : wiring_(wiring),
        status_every_(status_every),
        command_in_(wiring.rejections, wiring.command_channel, wiring.refusals.commands,
                    kCommandInvalid, std::move(key), false, joints),
        status_out_(wiring.status_channel) {}
  int status_every() const override { return status_every_; }
  void publish_status() override { status_out_.publish(wiring_.bus); }

 protected:
  const SimWiring wiring_;
  const int status_every_;
  nodes::Receiver<Command> command_in_;
  nodes::Outgoing<Status> status_out_;
};

class DmpfieldCommands final : public SimLinkBase<iiwa_command_t, iiwa_status_t> {
 public:
  DmpfieldCommands(const SimConfig& config, int n, const SimWiring& wiring)
      : SimLinkBase(wiring, config.status_every_n_steps, wiring.bus.key(), n),
        commander_(config.physics.watchdog_timeout) {
    iiwa_status_t& status = status_out_.message();
    status.num_joints = n;
    status.joint_position_measured.resize(n);
    status.joint_velocity_estimated.resize(n);
    status.joint_velocity_commanded.resize(n);
    status.joint_torque_measured.resize(n);
    status_out_.resize_buffer(ArmSimulator::kMaxFaultLength);  // + the fault
    command_in_.message().joint_velocity.reserve(n);
  }

  RobotProtocol protocol() const override { return RobotProtocol::kDmpfield; }

  void receive(const void* data, int size, std::int64_t receipt_utime, ArmSimulator& sim,
               double now, Lockstep& lockstep) override {
    const iiwa_command_t* command = command_in_.receive(data, size, receipt_utime);
    if (command == nullptr) return;
    const nodes::SourceVerdict source =
        commander_.accept(command->sender_id, command->sequence, now);
    if (source != nodes::SourceVerdict::kAccepted) {
      command_in_.reject_source(kCommandOtherSender, source, commander_);
      return;
    }
    if (!lockstep.takes(command->status_utime, "for status utime", wiring_.log)) return;
    const CommandOutcome outcome =
        sim.command_velocities(command->joint_velocity.data(), command->status_utime, now);
    lockstep.answer();
    if (outcome.clamped_joints > 0 && nodes::should_log(++clamped_)) {
      wiring_.log.print(stderr,
                        "iiwa-sim: clamped %d joint velocities of a command to their limits (%lld "
                        "commands clamped so far)\n",
                        outcome.clamped_joints, clamped_);
    }
    if (outcome.resumed) {
      wiring_.log.print(stderr, "iiwa-sim: watchdog: commands resumed at t = %.3f s\n",
                        sim.state().sim_time);
    }
  }

  std::int64_t fill_status(const SimState& state, const SimRefusals& refusals) override {
    to_iiwa_status(state, refusals.counts(), status_out_.message());
    return status_out_.message().utime;
  }

 private:
  // The planner followed: released when no valid command came for the watchdog timeout.
  nodes::SourceLock commander_;
  long long clamped_ = 0;
};

// Physics steps per Drake status period.
int drake_status_every(const SimConfig& config) {
  const double steps = nodes::kDrakeStatusPeriod * config.physics_rate;
  if (std::fabs(steps - std::round(steps)) > 1e-9 || steps < 1.0) {
    throw ConfigError(config.source + ": physics_rate = " + std::to_string(config.physics_rate) +
                      ": expected a multiple of 200 Hz with --protocol drake (a status every " +
                      "5 ms)");
  }
  return static_cast<int>(std::lround(steps));
}

class DrakeCommands final
    : public SimLinkBase<::drake::lcmt_iiwa_command, ::drake::lcmt_iiwa_status> {
 public:
  DrakeCommands(const SimConfig& config, const ArmModel& model, const ArmSimulator& sim,
                const SimWiring& wiring)
      : SimLinkBase(wiring, drake_status_every(config), nullptr, sim.num_joints()),
        driver_(model.chain.lower_limits(), model.chain.upper_limits(), sim.state().q, sim.dt(),
                nodes::kDrakeStatusPeriod) {
    if (wiring.bus.keyed()) throw std::invalid_argument(nodes::kDrakeKeyRefusal);
    const int n = sim.num_joints();
    status_out_.message().num_joints = n;
    for (std::vector<double>* array : nodes::drake_status_arrays(status_out_.message())) {
      array->resize(n);
    }
    status_out_.resize_buffer();
    command_in_.message().joint_position.reserve(n);
    command_in_.message().joint_torque.reserve(n);
  }

  RobotProtocol protocol() const override { return RobotProtocol::kDrake; }

  void receive(const void* data, int size, std::int64_t /*receipt_utime*/, ArmSimulator& /*sim*/,
               double /*now*/, Lockstep& lockstep) override {
    const ::drake::lcmt_iiwa_command* command = command_in_.receive(data, size, 0);
    if (command == nullptr) return;
    if (!lockstep.takes(command->utime, "of utime", wiring_.log)) return;
    const int clamped = driver_.accept(command->joint_position.data());
    command_utime_ = command->utime;
    lockstep.answer();
    if (clamped > 0 && nodes::should_log(++clamped_)) {
      wiring_.log.print(stderr,
                        "iiwa-sim: clamped %d joint positions of a command to the joint limits "
                        "minus 1 degree (%lld commands clamped so far)\n",
                        clamped, clamped_);
    }
  }

  void before_step(ArmSimulator& sim, double now) override {
    const Eigen::VectorXd& v = driver_.velocity_targets(sim.state().q);
    sim.command_velocities(v.data(), command_utime_, now);
  }

  std::int64_t fill_status(const SimState& state, const SimRefusals& /*refusals*/) override {
    ::drake::lcmt_iiwa_status& status = status_out_.message();
    status.utime = status_utime(state);
    driver_.fill_status(state, status);
    return status.utime;
  }

 private:
  DrakeDriver driver_;
  std::int64_t command_utime_ = 0;  // of the latest command taken
  long long clamped_ = 0;
};

}  // namespace

std::unique_ptr<SimArmLink> make_sim_link(RobotProtocol protocol, const SimConfig& config,
                                          const ArmModel& model, const ArmSimulator& sim,
                                          const SimWiring& wiring) {
  if (protocol == RobotProtocol::kDrake) {
    return std::make_unique<DrakeCommands>(config, model, sim, wiring);
  }
  return std::make_unique<DmpfieldCommands>(config, sim.num_joints(), wiring);
}

}  // namespace dmpfield::sim
