// SPDX-License-Identifier: BSD-3-Clause
// dmp-planner's node: the Planner's control tick fed by IIWA_STATUS, OBSTACLES and PLANNER_GOAL,
// publishing IIWA_COMMAND and PLANNER_STATE.
//
// PlannerNode is the node's logic without a loop or a clock of its own: handlers take the bytes
// of a received message and its receipt time, tick() answers the latest status, and every
// message goes out on the lcm::LCM it was given. The process (run(), planner_loop.cpp) drives it
// over UDP multicast; tests drive it over LCM's memq:// provider, and tools/replay from a log.
// PlannerNode only wires: the bus (common/receiver.hpp in, common/publisher.hpp out), the arm's
// protocol (arm_link.hpp: DmpfieldArm or DrakeArm, chosen at construction, each receiving the
// status and translating the planner's output into its command with translators.hpp), the
// operators' inputs (operator_inputs.hpp: GoalGate, ObstacleGate) and the Planner. Its
// definitions: planner_node.cpp (construction, tick, hold), planner_node_publish.cpp
// (PLANNER_STATE, PLANNER_OBSTACLES, progress lines).
//
// Realtime mode (run): ticks on absolute CLOCK_MONOTONIC deadlines (1 / planner.rate apart),
// each answering the latest IIWA_STATUS; between ticks LCM is handled by polling its file
// descriptor up to the next deadline. A tick that starts late counts as an overrun and the
// schedule continues from now: missed ticks are never caught up in a burst.
// Lockstep mode: one tick per IIWA_STATUS, answering it (deterministic with iiwa-sim
// --lockstep).
// Before the first status the planner waits and sends no command. On SIGINT or SIGTERM it sends
// a zero-velocity command and returns.
// Faults of the status stream: a status whose utime is not after the last one used is ignored
// and counted (statuses_ignored); when the last valid status is older than the status timeout
// (planner.status_timeout, realtime; at least kLockstepStatusTimeout of wall time in lockstep,
// where the simulator may be slow) the planner holds (Planner::hold: state HOLDING, one zero
// command, PLANNER_STATE still published) and resumes from the measured pose once statuses come
// again, whatever their utime (a restarted simulator counts from 0).
//
// planner.protocol drake (drake_commander.hpp): the status is drake.lcmt_iiwa_status (every 5 ms
// from drake-iiwa-driver or Drake's simulation) and each one is answered, in both modes, by one
// tick() that runs status period / planner period planner ticks (5 at 1 kHz: the DMP keeps its
// rate and its clock) and publishes one drake.lcmt_iiwa_command, utime copied from the status,
// num_torques 0. The ticks after the first see the measured pose advanced by the velocities
// commanded since the status. On stop it repeats the last command (the arm holds).
// Messages of the other protocol on the status channel are rejected and the log names their
// type by fingerprint.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/async_log.hpp"
#include "common/message_auth.hpp"
#include "common/publisher.hpp"
#include "common/receiver.hpp"
#include "dmp_planner/arm_link.hpp"
#include "dmp_planner/detour_worker.hpp"
#include "dmp_planner/operator_inputs.hpp"
#include "dmp_planner/translators.hpp"
#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/iiwa_command_t.hpp"
#include "dmpfield/obstacles_t.hpp"
#include "dmpfield/planner/planner.hpp"
#include "dmpfield/planner_state_t.hpp"

namespace dmpfield::planner_node {

// The channels the node talks to the arm on (both protocols).
struct RobotLink {
  std::string status_channel = "IIWA_STATUS";
  std::string command_channel = "IIWA_COMMAND";
};
// s of wall time: the least status timeout in lockstep.
inline constexpr double kLockstepStatusTimeout = 1.0;

struct Options {
  std::string config_path;
  RobotLink link;
  std::string lcm_url;  // empty: LCM's default
  bool lockstep = false;
  int realtime_priority = 0;  // SCHED_FIFO priority, 0: the default scheduler
  // --key FILE (else planner.key_file): sign what the node sends and accept only messages signed
  // with it (message_auth.hpp); null: unkeyed.
  std::shared_ptr<const nodes::MessageKey> key;
};

// PLANNER_STATE and PLANNER_OBSTACLES with their buffers, sized at construction: what the node
// publishes besides the command.
class StateOutbox {
 public:
  explicit StateOutbox(const Planner& planner);
  void publish_state(nodes::Publisher& bus, const PlannerOutput& out, std::int64_t status_utime,
                     double compute, double period_error, const StateCounts& counts);
  void publish_obstacles(nodes::Publisher& bus, const Planner& planner, std::int64_t unix_utime);
  const planner_state_t& state() const { return state_; }

 private:
  planner_state_t state_{};
  std::vector<std::uint8_t> state_buffer_;
  obstacles_t obstacles_{};  // kCapacity entries reserved
  std::vector<std::uint8_t> obstacles_buffer_;
};

// The progress lines' bookkeeping: the state last logged and, since the last line, the worst
// compute time and |period error| (s).
class Progress {
 public:
  void note(double compute, double period_error);
  // True (once) when `state` differs from the one last logged; *previous: that one.
  bool state_changed(PlannerState state, PlannerState* previous);
  // True once per second of the planner's clock; the worst values are then read and reset.
  bool line_due(double clock);
  double worst_compute() const { return worst_compute_; }
  double worst_period_error() const { return worst_period_error_; }
  void reset_worst();

 private:
  long long last_second_ = -1;
  double worst_period_error_ = 0.0;
  double worst_compute_ = 0.0;
  PlannerState last_state_ = PlannerState::kWaiting;
};

class PlannerNode {
 public:
  // Builds the Planner (throws std::invalid_argument when the configuration does not fit the
  // robot, std::runtime_error for the URDF). Publishes on `lcm` and logs to `log`; both must
  // outlive the node. Subscribes nothing: subscribe() or the caller's own dispatch does. The
  // protocol is config.planner.protocol; throws std::invalid_argument when it is drake and the
  // planner's rate is not a multiple of the status rate (200 Hz). With a key (not null) every
  // IIWA_COMMAND and PLANNER_OBSTACLES is signed with it, and IIWA_STATUS, OBSTACLES and
  // PLANNER_GOAL are accepted only when signed with it, fresh and not replayed
  // (message_auth.hpp); throws std::invalid_argument for a key with the drake protocol, whose
  // messages carry no MAC. Without a key, OBSTACLES and PLANNER_GOAL must still come with a
  // rising sequence per sender.
  PlannerNode(const PlannerConfig& config, lcm::LCM& lcm, nodes::AsyncLog& log,
              const RobotLink& link = {}, std::shared_ptr<const nodes::MessageKey> key = nullptr);
  PlannerNode(const PlannerNode&) = delete;
  PlannerNode& operator=(const PlannerNode&) = delete;

  // Subscribes the handlers below to the status channel, OBSTACLES and PLANNER_GOAL on the node's
  // LCM, with the receipt times of the process clocks (nodes::monotonic_seconds, Unix time).
  void subscribe();

  // A received message: its bytes and receipt time. `now`: s on the caller's monotonic clock
  // (the one tick() is given); `unix_utime` / `arrival_utime`: us since the Unix epoch, when the
  // datagram arrived (nodes::arrival_utime; 0: now), against which obstacle message ages and
  // authenticated messages' freshness are judged. Invalid messages are rejected, counted and
  // logged, and change nothing.
  void handle_status(const void* data, int size, double now, std::int64_t arrival_utime = 0);
  void handle_obstacles(const void* data, int size, std::int64_t unix_utime);
  void handle_goal(const void* data, int size, std::int64_t arrival_utime = 0);

  // One control tick answering the latest status, at `now` (s, the handlers' monotonic clock):
  // publishes IIWA_COMMAND and PLANNER_STATE. period_error: s, actual minus nominal period.
  // Allocates nothing.
  void tick(double now, double period_error);
  // No status to answer at `now`: holds when the last one is older than the status timeout,
  // else publishes PLANNER_STATE only (while waiting). Allocates nothing.
  void idle(double now);
  // PLANNER_STATE without a tick (while waiting for a status).
  void publish_state(double compute, double period_error);
  // The status timeout (s of the handlers' clock); default planner.status_timeout.
  void set_status_timeout(double seconds);
  double status_timeout() const { return feed_.timeout(); }
  // A zero-velocity IIWA_COMMAND answering the latest status (on stop).
  void send_zero_command(double now);
  // PLANNER_OBSTACLES: every obstacle the planner holds (configured ones with negative ids) at
  // its clock, as ADD_OR_UPDATE entries with the true radius, stamped `unix_utime` (us). The
  // loops call it every kObstaclesPeriod, outside the tick; its message and buffer are sized at
  // construction.
  void publish_obstacles(std::int64_t unix_utime);
  static constexpr double kObstaclesPeriod = 0.1;  // s

  bool has_status() const { return feed_.has(); }
  bool status_pending() const { return feed_.pending(); }  // received and not yet answered
  double last_status_time() const { return feed_.last_time(); }
  void count_overrun() { ++counts_.overruns; }
  // Command utimes count from this time (s, the handlers' clock; default 0).
  void set_clock_origin(double origin) { clock_origin_ = origin; }

  const Planner& planner() const { return planner_; }
  // The last velocity command published (dmpfield protocol; empty with Drake's).
  const iiwa_command_t& command() const { return arm_->command(); }
  RobotProtocol protocol() const { return arm_->protocol(); }
  int ticks_per_status() const { return arm_->ticks_per_status(); }  // drake: per status
  const planner_state_t& state() const { return outbox_.state(); }   // the last one published
  long long commands_sent() const { return counts_.commands_sent; }
  long long overruns() const { return counts_.overruns; }
  long long rejected() const { return refusals_.rejected.value; }
  // The refusals of one kind (planner_rejections.hpp, e.g. obstacle_kind(kOverlaps)).
  long long rejected(int kind) const { return rejections_.kinds().total(kind); }
  long long statuses_ignored() const { return refusals_.ignored.value; }

 private:
  struct TickCounts {
    long long commands_sent = 0;
    long long overruns = 0;
  };
  void report(const PlannerOutput& out, double compute, double period_error);
  void hold(double now, double period_error, const char* reason);
  std::int64_t command_utime(double now) const;

  nodes::AsyncLog& log_;
  Planner planner_;
  lcm::LCM& lcm_;
  const RobotLink link_;
  nodes::Publisher bus_;  // signs with the key (null: unkeyed)
  Refusals refusals_;
  nodes::Rejections rejections_;  // planner_rejections.hpp
  StatusFeed feed_;
  std::unique_ptr<ArmLink> arm_;
  GoalGate goals_;
  ObstacleGate obstacles_;
  StateOutbox outbox_;
  Progress progress_;
  TickCounts counts_;
  double clock_origin_ = 0.0;
  DetourWorker detour_;  // planner.arm_detour's thread (none when off); last: stopped first
};

// The process: builds the node on options.lcm_url and runs it until a stop signal; returns the
// exit code (0). Throws std::runtime_error when LCM fails, std::invalid_argument when the
// configuration does not fit the robot.
int run(const PlannerConfig& config, const Options& options);

}  // namespace dmpfield::planner_node
