// SPDX-License-Identifier: BSD-3-Clause
// The two ArmLinks (arm_link.hpp): the status's checks (the one source followed, utimes: stale,
// reordered, jumping; Drake's gap), the commands answering it, and StatusFeed.
#include "dmp_planner/arm_link.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "common/drake_iiwa.hpp"
#include "common/lcm_loop.hpp"
#include "common/log_rate.hpp"
#include "common/message_auth.hpp"
#include "common/sender.hpp"
#include "dmp_planner/drake_commander.hpp"
#include "dmp_planner/planner_rejections.hpp"
#include "drake/lcmt_iiwa_command.hpp"
#include "drake/lcmt_iiwa_status.hpp"

namespace dmpfield::planner_node {
namespace {

// A gap in the status longer than this restarts the commanded position at the measured one.
constexpr double kDrakeStatusGap = 0.1;  // s

// A status whose utime is further than this after the last one's is refused (a clock that jumps
// ahead: the simulator's utime is its sim time and advances by one status period).
constexpr std::int64_t kMaxStatusJump = 1000000;  // us

std::string not_after(std::int64_t utime, std::int64_t last) {
  return "utime " + std::to_string(utime) + " not after the last one's " + std::to_string(last);
}

// What both links have: the status's receiver and the command going out.
template <class Status, class Command>
class ArmLinkBase : public ArmLink {
 public:
  ArmLinkBase(const NodeWiring& wiring, std::shared_ptr<const nodes::MessageKey> key, int joints)
      : wiring_(wiring),
        status_in_(wiring.rejections, wiring.status_channel, wiring.refusals.rejected,
                   kStatusInvalid, std::move(key), false, joints),
        command_out_(wiring.command_channel) {}

 protected:
  void publish_command() { command_out_.publish(wiring_.bus); }

  const NodeWiring wiring_;
  nodes::Receiver<Status> status_in_;
  nodes::Outgoing<Command> command_out_;
};

class DmpfieldArm final : public ArmLinkBase<iiwa_status_t, iiwa_command_t> {
 public:
  DmpfieldArm(const Planner& planner, const NodeWiring& wiring)
      : ArmLinkBase(wiring, wiring.bus.key(), planner.chain().num_joints()) {
    const int n = planner.chain().num_joints();
    iiwa_status_t& status = status_in_.message();
    status.joint_position_measured.reserve(n);
    status.joint_velocity_estimated.reserve(n);
    status.joint_velocity_commanded.reserve(n);
    status.joint_torque_measured.reserve(n);
    command_out_.message().num_joints = n;
    command_out_.message().joint_velocity.assign(n, 0.0);
    command_out_.resize_buffer();
    zero_ = Eigen::VectorXd::Zero(n);
  }

  RobotProtocol protocol() const override { return RobotProtocol::kDmpfield; }
  void set_status_timeout(double seconds) override { source_.set_release_after(seconds); }

  void receive(const void* data, int size, double now, std::int64_t receipt_utime,
               const Planner& planner, StatusFeed& feed) override {
    const iiwa_status_t* status = status_in_.receive(data, size, receipt_utime);
    if (status == nullptr) return;
    // The source is checked first and committed only once the status is used: a status refused
    // for its utime (a forgery with the simulator's id and a higher sequence) leaves the followed
    // sequence as it was.
    const nodes::SourceVerdict source = source_.check(status->sender_id, status->sequence, now);
    if (source != nodes::SourceVerdict::kAccepted) {
      if (source == nodes::SourceVerdict::kOtherSender) {
        if (!second_source(now, feed)) {
          std::snprintf(second_source_reason_, sizeof(second_source_reason_),
                        "two sources of %s (ids %lld, %lld)", status_in_.channel(),
                        static_cast<long long>(source_.id()),
                        static_cast<long long>(status->sender_id));
          wiring_.log.print(stderr, "dmp-planner: %s: holding until only one is heard for %g s\n",
                            second_source_reason_, feed.timeout());
        }
        second_source_time_ = now;
      }
      status_in_.reject_source(kStatusSecondSource, source, source_);
      return;
    }
    // After a hold any utime is taken: the simulator may have restarted, its clock from 0.
    const bool holding = planner.output().state == PlannerState::kHolding;
    const bool checked = feed.has() && !holding;
    if (checked && status->utime > feed.utime() + kMaxStatusJump) {
      status_in_.reject(kStatusTimeJump, status->sender_id, [&] {
        return "utime " + std::to_string(status->utime) + " more than " +
               std::to_string(kMaxStatusJump / 1000000) + " s after the last status's " +
               std::to_string(feed.utime());
      });
      return;
    }
    // Older than (or as old as) the last status used: stale, reordered or duplicated.
    if (checked && status->utime <= feed.utime()) {
      status_in_.reject(kStatusNotAfter, status->sender_id, wiring_.refusals.ignored,
                        [&] { return not_after(status->utime, feed.utime()); });
      return;
    }
    source_.commit(status->sender_id, status->sequence, now);
    feed.take(*status, now);
  }

  TickGate gate(double now, const StatusFeed& feed, const char** reason) const override {
    if (feed.stale(now)) {
      *reason = feed.hold_reason();
      return TickGate::kHold;
    }
    if (second_source(now, feed)) {
      // Two simulators (or a forger) publish statuses: which pose is the arm's is unknown. Hold,
      // answering the followed source's statuses with zero velocity (a lockstep simulator steps
      // on at once), until no second source was heard for status_timeout.
      *reason = second_source_reason_;
      return TickGate::kHoldAnswering;
    }
    return TickGate::kTick;
  }

  double tick(Planner& planner, const StatusFeed& feed, std::int64_t utime) override {
    const double start = nodes::monotonic_seconds();
    const PlannerOutput& out = planner.tick(feed.q(), feed.dq());
    const double compute = nodes::monotonic_seconds() - start;
    to_velocity_command(out.joint_velocity, utime, feed.utime(), command_out_.message());
    publish_command();
    return compute;
  }

  void send_zero(const StatusFeed& feed, std::int64_t utime) override {
    to_velocity_command(zero_, utime, feed.utime(), command_out_.message());
    publish_command();
  }

  const iiwa_command_t& command() const override { return command_out_.message(); }

 private:
  bool second_source(double now, const StatusFeed& feed) const {
    return second_source_time_ >= 0.0 && now - second_source_time_ <= feed.timeout();
  }

  // The simulator followed (released after status_timeout without its status), and the last
  // status from a second source: HOLDING for status_timeout after it.
  nodes::SourceLock source_{0.0};
  double second_source_time_ = -1.0;
  char second_source_reason_[96] = "";
  Eigen::VectorXd zero_;
};

// Planner ticks per Drake status period; throws when the rate does not divide it.
int drake_ticks_per_status(const Planner& planner) {
  const double ticks = nodes::kDrakeStatusPeriod / planner.period();
  if (ticks < 1.0 - 1e-9 || std::fabs(ticks - std::round(ticks)) > 1e-6) {
    throw std::invalid_argument("planner.rate = " + std::to_string(1.0 / planner.period()) +
                                ": expected a multiple of 200 Hz with planner.protocol drake "
                                "(a status every 5 ms)");
  }
  return static_cast<int>(std::lround(ticks));
}

class DrakeArm final : public ArmLinkBase<::drake::lcmt_iiwa_status, ::drake::lcmt_iiwa_command> {
 public:
  DrakeArm(const Planner& planner, const NodeWiring& wiring)
      : ArmLinkBase(wiring, nullptr, planner.chain().num_joints()),
        ticks_per_status_(drake_ticks_per_status(planner)),
        commander_(planner.chain().lower_limits(), planner.chain().upper_limits(),
                   planner.chain().velocity_limits(), nodes::kDrakeStatusPeriod),
        q_tick_(Eigen::VectorXd::Zero(planner.chain().num_joints())),
        dq_tick_(q_tick_) {
    if (wiring.bus.keyed()) throw std::invalid_argument(nodes::kDrakeKeyRefusal);
    const int n = planner.chain().num_joints();
    for (std::vector<double>* array : nodes::drake_status_arrays(status_in_.message())) {
      array->reserve(n);
    }
    ::drake::lcmt_iiwa_command& command = command_out_.message();
    command.num_joints = n;
    command.joint_position.assign(n, 0.0);
    command.num_torques = 0;
    command_out_.resize_buffer();
  }

  RobotProtocol protocol() const override { return RobotProtocol::kDrake; }
  int ticks_per_status() const override { return ticks_per_status_; }

  void receive(const void* data, int size, double now, std::int64_t /*receipt_utime*/,
               const Planner& /*planner*/, StatusFeed& feed) override {
    const ::drake::lcmt_iiwa_status* status = status_in_.receive(data, size, 0);
    if (status == nullptr) return;
    const bool gap = now - feed.last_time() > kDrakeStatusGap;
    // Not after the last status used (reordered or duplicated): ignored, as with the dmpfield
    // protocol; after a gap any utime is taken (a restarted driver).
    if (feed.has() && !gap && status->utime <= feed.utime()) {
      status_in_.reject(kStatusNotAfter, 0, wiring_.refusals.ignored,
                        [&] { return not_after(status->utime, feed.utime()); });
      return;
    }
    const double since = now - feed.last_time();
    feed.take(*status, now);
    if (!commander_.started() || gap) {
      if (commander_.started()) {
        wiring_.log.print(stderr,
                          "dmp-planner: no status for %.3f s: commanding from the measured pose "
                          "again (%lld times)\n",
                          since, ++restarts_);
      }
      commander_.restart(feed.q());
    }
  }

  TickGate gate(double, const StatusFeed&, const char**) const override { return TickGate::kTick; }

  double tick(Planner& planner, const StatusFeed& feed, std::int64_t /*utime*/) override {
    const double start = nodes::monotonic_seconds();
    const double dt = planner.period();
    q_tick_ = feed.q();
    dq_tick_ = feed.dq();
    for (int k = 0; k < ticks_per_status_; ++k) {
      const PlannerOutput& out = planner.tick(q_tick_, dq_tick_);
      commander_.integrate(out.joint_velocity, dt);
      q_tick_ += out.joint_velocity * dt;
      dq_tick_ = out.joint_velocity;
    }
    const double compute = nodes::monotonic_seconds() - start;
    ::drake::lcmt_iiwa_command& command = command_out_.message();
    const int limited = commander_.finish(command.joint_position.data());
    if (limited > 0 && nodes::should_log(++limited_)) {
      wiring_.log.print(stderr,
                        "dmp-planner: limited %d joint positions of a command to one status "
                        "period of the velocity limits or to the joint limits minus 1 degree "
                        "(%lld commands so far)\n",
                        limited, limited_);
    }
    command.utime = feed.utime();  // as Drake's plan runners: the answered status's utime
    publish_command();
    return compute;
  }

  void send_zero(const StatusFeed& feed, std::int64_t /*utime*/) override {
    if (!commander_.started()) return;  // nothing was commanded: the arm holds anyway
    ::drake::lcmt_iiwa_command& command = command_out_.message();
    for (int j = 0; j < command.num_joints; ++j) {
      command.joint_position[j] = commander_.last_command()[j];
    }
    command.utime = feed.utime();
    publish_command();
  }

 private:
  const int ticks_per_status_;
  DrakeCommander commander_;
  Eigen::VectorXd q_tick_;   // rad, the pose a planner tick within a status period sees
  Eigen::VectorXd dq_tick_;  // rad/s
  long long limited_ = 0;    // commands with a joint limited by DrakeCommander::finish
  long long restarts_ = 0;
};

}  // namespace

void StatusFeed::set_timeout(double seconds) {
  timeout_ = seconds;
  char reason[64];
  std::snprintf(reason, sizeof(reason), "no IIWA_STATUS for %g s", seconds);
  hold_reason_ = reason;
}

const iiwa_command_t& ArmLink::command() const {
  static const iiwa_command_t kNone{};
  return kNone;
}

std::unique_ptr<ArmLink> make_arm_link(RobotProtocol protocol, const Planner& planner,
                                       const NodeWiring& wiring) {
  if (protocol == RobotProtocol::kDrake) return std::make_unique<DrakeArm>(planner, wiring);
  return std::make_unique<DmpfieldArm>(planner, wiring);
}

}  // namespace dmpfield::planner_node
