// SPDX-License-Identifier: BSD-3-Clause
#include "dmp_monitor/monitor_node.hpp"

#include <algorithm>
#include <cstdio>

#include <lcm/lcm-cpp.hpp>

#include "common/bounded_decode.hpp"
#include "common/channels.hpp"
#include "common/lcm_loop.hpp"
#include "common/log_rate.hpp"
#include "common/message_checks.hpp"
#include "common/obstacle_messages.hpp"
#include "dmp_monitor/run_monitor.hpp"

namespace dmpfield::monitor {
namespace {

constexpr double kProgressPeriod = 1.0;  // s of wall time between progress lines

class MonitorNode {
 public:
  MonitorNode(const MonitorOptions& options, const nodes::StopSignals& signals)
      : options_(options),
        monitor_(SerialChain::from_urdf_file(options.urdf)),
        lcm_(options.lcm_url),
        loop_(lcm_, signals),
        status_auth_(options.key, false),
        command_auth_(options.key, false) {
    const int n = monitor_.num_joints();
    status_.joint_position_measured.reserve(n);
    status_.joint_velocity_estimated.reserve(n);
    status_.joint_velocity_commanded.reserve(n);
    status_.joint_torque_measured.reserve(n);
    if (options.protocol == RobotProtocol::kDrake) {
      status_.joint_velocity_commanded.assign(n, 0.0);
      status_.joint_torque_measured.assign(n, 0.0);
      status_.flange_clearance = kNoObstacle;  // not carried by Drake's status
      status_.arm_clearance = kNoObstacle;
      lcm_.subscribe(options.status_channel, &MonitorNode::on_drake_status, this);
    } else {
      lcm_.subscribe(options.status_channel, &MonitorNode::on_status, this);
    }
    lcm_.subscribe(nodes::kPlannerStateChannel, &MonitorNode::on_planner_state, this);
    lcm_.subscribe(options.command_channel, &MonitorNode::on_command, this);
  }

  int run() {
    if (!options_.quiet) {
      std::printf("dmp-monitor: listening on %s, %s, %s (timeout %g s)\n",
                  options_.status_channel.c_str(), nodes::kPlannerStateChannel,
                  options_.command_channel.c_str(), options_.timeout);
    }
    const double start = nodes::monotonic_seconds();
    const double deadline = start + options_.timeout;
    double next_progress = start + kProgressPeriod;
    while (!monitor_.finished() && !nodes::StopSignals::requested()) {
      const double now = nodes::monotonic_seconds();
      if (now >= deadline) break;
      if (now >= next_progress) {
        if (!options_.quiet) std::printf("%s\n", monitor_.progress_line().c_str());
        next_progress += kProgressPeriod;
      }
      loop_.handle_until(std::min(deadline, next_progress), [this] { return monitor_.finished(); });
    }
    monitor_.finish(nodes::StopSignals::requested() ? RunEnd::kInterrupted : RunEnd::kTimeout);
    const RunSummary summary = monitor_.summary();
    if (!options_.quiet) std::printf("%s\n", monitor_.progress_line().c_str());
    std::printf("%s\n", to_json(summary).c_str());
    return exit_code(summary);
  }

 private:
  template <class Reason>
  void reject(const char* channel, Reason reason) {
    monitor_.on_rejected();
    ++rejected_;
    if (nodes::should_log(rejected_)) {
      std::fprintf(stderr, "dmp-monitor: ignored %s: %s (%lld ignored so far)\n", channel,
                   reason().c_str(), rejected_);
    }
  }

  // With a key: signed for `channel` with it, fresh and not replayed (no decoding needed: the
  // trailer of an authentic message is the sender's). False (rejected, counted, logged) if not.
  bool authentic(nodes::MessageVerifier& verifier, const char* channel,
                 const lcm::ReceiveBuffer* buffer) {
    if (!verifier.keyed()) return true;
    const std::int64_t arrival = nodes::arrival_utime(buffer);
    nodes::AuthCheck check =
        verifier.authenticate(channel, buffer->data, static_cast<int>(buffer->data_size), arrival);
    if (check.ok()) check = verifier.accept_sequence(check.sender_id, check.sequence, arrival);
    if (check.ok()) return true;
    monitor_.on_rejected();
    ++rejected_;
    if (check.log) {
      std::fprintf(stderr, "dmp-monitor: ignored %s: %s (%lld ignored so far)\n", channel,
                   nodes::describe(check).c_str(), rejected_);
    }
    return false;
  }

  void on_status(const lcm::ReceiveBuffer* buffer, const std::string&) {
    if (!authentic(status_auth_, options_.status_channel.c_str(), buffer)) return;
    const nodes::MessageCheck check = nodes::receive_iiwa_status(
        buffer->data, static_cast<int>(buffer->data_size), monitor_.num_joints(), status_);
    if (!check.ok()) {
      reject(options_.status_channel.c_str(), [&] {
        return nodes::describe_received(check, buffer->data, static_cast<int>(buffer->data_size));
      });
      return;
    }
    monitor_.on_status(status_);
  }

  // Drake's status as the project's: positions and velocities; the sim time from utime.
  void on_drake_status(const lcm::ReceiveBuffer* buffer, const std::string&) {
    const nodes::MessageCheck check = nodes::receive_drake_iiwa_status(
        buffer->data, static_cast<int>(buffer->data_size), monitor_.num_joints(), drake_status_);
    if (!check.ok()) {
      reject(options_.status_channel.c_str(), [&] {
        return nodes::describe_received(check, buffer->data, static_cast<int>(buffer->data_size));
      });
      return;
    }
    status_.num_joints = drake_status_.num_joints;
    status_.utime = drake_status_.utime;
    status_.sim_time = static_cast<double>(drake_status_.utime) * 1e-6;
    status_.joint_position_measured = drake_status_.joint_position_measured;
    status_.joint_velocity_estimated = drake_status_.joint_velocity_estimated;
    status_.watchdog_engaged = false;
    monitor_.on_status(status_);
  }

  void on_planner_state(const lcm::ReceiveBuffer* buffer, const std::string&) {
    if (!nodes::decode_message(state_, buffer->data, static_cast<int>(buffer->data_size))) {
      reject(nodes::kPlannerStateChannel,
             [] { return std::string("not a decodable planner_state_t"); });
      return;
    }
    monitor_.on_planner_state(state_);
  }

  void on_command(const lcm::ReceiveBuffer* buffer, const std::string&) {
    if (!authentic(command_auth_, options_.command_channel.c_str(), buffer)) return;
    monitor_.on_command();
  }

  const MonitorOptions options_;
  RunMonitor monitor_;
  lcm::LCM lcm_;
  nodes::LcmLoop loop_;
  iiwa_status_t status_{};
  ::drake::lcmt_iiwa_status drake_status_{};
  planner_state_t state_{};
  nodes::MessageVerifier status_auth_;
  nodes::MessageVerifier command_auth_;
  long long rejected_ = 0;
};

}  // namespace

int run_monitor(const MonitorOptions& options) {
  const nodes::StopSignals signals;
  MonitorNode node(options, signals);
  return node.run();
}

}  // namespace dmpfield::monitor
