// SPDX-License-Identifier: BSD-3-Clause
// dmp-planner's side of the arm: the status it receives and the command answering it, one class
// per wire protocol behind ArmLink, chosen once at construction (make_arm_link):
// - DmpfieldArm (planner.protocol dmpfield): dmpfield.iiwa_status_t in, with the one source
//   followed (common/sender.hpp), utimes that must rise and not jump, a hold while a second
//   source is heard; dmpfield.iiwa_command_t of joint velocities out, one per planner tick.
// - DrakeArm (drake): drake.lcmt_iiwa_status in (every 5 ms), answered by one
//   drake.lcmt_iiwa_command of joint positions after ticks_per_status planner ticks
//   (drake_commander.hpp); a gap in the status restarts the commanded position at the measured.
// Both receive through common/receiver.hpp, translate with translators.hpp, publish through the
// node's common/publisher.hpp and reject through its Rejections (planner_rejections.hpp). The
// latest accepted measurement and its age are the StatusFeed both share with PlannerNode.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/async_log.hpp"
#include "common/publisher.hpp"
#include "common/receiver.hpp"
#include "dmp_planner/translators.hpp"
#include "dmpfield/config/robot_protocol.hpp"
#include "dmpfield/iiwa_command_t.hpp"
#include "dmpfield/planner/planner.hpp"

namespace dmpfield::planner_node {

// The latest status taken: the measured pose, its utime and receipt time (s, the handlers'
// monotonic clock), and whether it is stale (older than the status timeout) or still unanswered.
class StatusFeed {
 public:
  explicit StatusFeed(int joints)
      : q_(Eigen::VectorXd::Zero(joints)), dq_(Eigen::VectorXd::Zero(joints)) {}

  // A status that passed every check, received at `now`, read by its translator.
  template <class Status>
  void take(const Status& status, double now);

  void set_timeout(double seconds);
  double timeout() const { return timeout_; }
  const char* hold_reason() const { return hold_reason_.c_str(); }  // "no IIWA_STATUS for 1 s"
  bool stale(double now) const { return have_ && now - last_time_ > timeout_; }
  bool has() const { return have_; }
  bool pending() const { return pending_; }
  void answered() { pending_ = false; }
  double last_time() const { return last_time_; }
  std::int64_t utime() const { return utime_; }
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& dq() const { return dq_; }

 private:
  Eigen::VectorXd q_;   // rad
  Eigen::VectorXd dq_;  // rad/s
  bool have_ = false;
  bool pending_ = false;
  std::int64_t utime_ = 0;
  double last_time_ = 0.0;
  double timeout_ = 0.0;
  std::string hold_reason_;  // the static text of the HOLDING state
};

template <class Status>
void StatusFeed::take(const Status& status, double now) {
  read_measurement(status, q_, dq_);
  utime_ = status.utime;
  last_time_ = now;
  have_ = true;
  pending_ = true;
}

// What a tick may do (ArmLink::gate): run the planner, or hold (and answer with zero velocity).
enum class TickGate { kTick, kHold, kHoldAnswering };

// The node's refusal counts: messages_rejected, and statuses_ignored (kStatusNotAfter).
struct Refusals {
  nodes::RefusalCount rejected;
  nodes::RefusalCount ignored{0, "ignored"};
};

class ArmLink {
 public:
  virtual ~ArmLink() = default;
  virtual RobotProtocol protocol() const = 0;
  virtual int ticks_per_status() const { return 1; }  // planner ticks per status
  virtual void set_status_timeout(double /*seconds*/) {}
  // A status's bytes received at `now` (s) and receipt_utime (us, Unix): checked, translated and
  // taken by `feed`, or rejected.
  virtual void receive(const void* data, int size, double now, std::int64_t receipt_utime,
                       const Planner& planner, StatusFeed& feed) = 0;
  // Whether the tick at `now` runs; else *reason is the hold's static text.
  virtual TickGate gate(double now, const StatusFeed& feed, const char** reason) const = 0;
  // Runs the planner on the latest status and publishes the command answering it (utime: us of
  // the node's clock). Returns the planner's compute time (s). Allocates nothing.
  virtual double tick(Planner& planner, const StatusFeed& feed, std::int64_t utime) = 0;
  // A zero-velocity command (Drake's: the last position again) answering the latest status.
  virtual void send_zero(const StatusFeed& feed, std::int64_t utime) = 0;
  // The last velocity command published (dmpfield protocol; empty with Drake's).
  virtual const iiwa_command_t& command() const;
};

// What the arm links share of their node: its bus, log and rejections.
struct NodeWiring {
  nodes::Publisher& bus;
  nodes::AsyncLog& log;
  nodes::Rejections& rejections;
  Refusals& refusals;
  std::string status_channel;
  std::string command_channel;
};

// The link of `protocol` for `planner`'s arm. Throws std::invalid_argument for Drake's protocol
// with a key (its messages carry no MAC) or a planner rate that is not a multiple of 200 Hz.
std::unique_ptr<ArmLink> make_arm_link(RobotProtocol protocol, const Planner& planner,
                                       const NodeWiring& wiring);

}  // namespace dmpfield::planner_node
