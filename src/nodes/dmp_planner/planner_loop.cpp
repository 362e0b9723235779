// SPDX-License-Identifier: BSD-3-Clause
// The dmp-planner process's loops around PlannerNode: realtime (fixed-rate deadlines) and
// lockstep (one tick per status). See planner_node.hpp.
#include <algorithm>
#include <cstdio>
#include <string>

#include "common/drake_iiwa.hpp"
#include "common/lcm_loop.hpp"
#include "common/obstacle_messages.hpp"
#include "dmp_planner/planner_node.hpp"

namespace dmpfield::planner_node {
namespace {

constexpr double kWaitingStatePeriod = 0.1;  // s between PLANNER_STATE messages while waiting

// PLANNER_OBSTACLES every PlannerNode::kObstaclesPeriod, after a tick (never inside one).
void publish_obstacles_when_due(PlannerNode& node, double now, double& last) {
  if (now - last < PlannerNode::kObstaclesPeriod) return;
  last = now;
  node.publish_obstacles(nodes::unix_utime_now());
}

void run_realtime(PlannerNode& node, nodes::LcmLoop& loop) {
  const double period = node.planner().period();
  double deadline = nodes::monotonic_seconds() + period;
  double last_waiting_state = 0.0;
  double last_tick = 0.0;
  double last_obstacles = -PlannerNode::kObstaclesPeriod;
  while (!nodes::StopSignals::requested()) {
    loop.handle_until(deadline);
    if (nodes::StopSignals::requested()) break;
    const double start = nodes::monotonic_seconds();
    if (node.has_status()) {  // the node holds when the status is older than its timeout
      const double period_error = last_tick > 0.0 ? start - last_tick - period : 0.0;
      last_tick = start;
      node.tick(start, period_error);
    } else {
      last_tick = 0.0;
      if (start - last_waiting_state > kWaitingStatePeriod) {
        last_waiting_state = start;
        node.publish_state(0.0, 0.0);
      }
    }
    publish_obstacles_when_due(node, start, last_obstacles);
    deadline += period;
    const double end = nodes::monotonic_seconds();
    if (end > deadline) {
      node.count_overrun();
      deadline = end + period;
    }
  }
}

// One tick per status: lockstep, and Drake's protocol in both modes (every status is answered).
// nominal_period > 0: the period error is the time between ticks minus it (0 in lockstep).
void run_per_status(PlannerNode& node, nodes::LcmLoop& loop, double nominal_period) {
  double last_waiting_state = 0.0;
  double last_tick = 0.0;
  double last_obstacles = -PlannerNode::kObstaclesPeriod;
  while (!nodes::StopSignals::requested()) {
    loop.handle_until(nodes::monotonic_seconds() + kWaitingStatePeriod,
                      [&node] { return node.status_pending(); });
    const double now = nodes::monotonic_seconds();
    if (node.status_pending()) {
      const bool timed =
          nominal_period > 0.0 && last_tick > 0.0 && now - last_tick < 2.0 * nominal_period;
      node.tick(now, timed ? now - last_tick - nominal_period : 0.0);
      last_tick = now;
    } else if (now - last_waiting_state > kWaitingStatePeriod) {
      last_waiting_state = now;
      node.idle(now);
    }
    publish_obstacles_when_due(node, now, last_obstacles);
  }
}

}  // namespace

int run(const PlannerConfig& config, const Options& options) {
  const nodes::StopSignals signals;
  if (options.realtime_priority > 0 && !nodes::use_realtime_priority(options.realtime_priority)) {
    std::fprintf(stderr,
                 "dmp-planner: SCHED_FIFO priority %d refused, using the default scheduler\n",
                 options.realtime_priority);
  }
  nodes::AsyncLog log;  // the loop never blocks on a slow reader of its output
  lcm::LCM lcm(options.lcm_url);
  nodes::LcmLoop loop(lcm, signals);
  PlannerNode node(config, lcm, log, options.link, options.key);
  if (options.lockstep) {
    node.set_status_timeout(std::max(node.status_timeout(), kLockstepStatusTimeout));
  }
  node.subscribe();
  log.print(stdout,
            "dmp-planner: %s, %d joints, %g Hz, tau %.3f s, %s mode, %d obstacle(s) configured\n",
            options.config_path.c_str(), node.planner().chain().num_joints(),
            1.0 / node.planner().period(), node.planner().tau(),
            options.lockstep ? "lockstep" : "realtime", static_cast<int>(config.obstacles.size()));
  log.print(stdout, "dmp-planner: %s protocol, status on %s, commands on %s%s\n",
            to_string(node.protocol()), options.link.status_channel.c_str(),
            options.link.command_channel.c_str(),
            node.protocol() == RobotProtocol::kDrake
                ? (", " + std::to_string(node.ticks_per_status()) +
                   " planner ticks per status, one command per status")
                      .c_str()
                : "");
  log.print(stdout, "dmp-planner: %s\n",
            options.key
                ? "key given: every command, status, obstacle and goal is signed and checked"
                : "no key: messages are neither signed nor checked for a MAC");
  node.set_clock_origin(nodes::monotonic_seconds());
  if (options.lockstep) {
    run_per_status(node, loop, 0.0);
  } else if (node.protocol() == RobotProtocol::kDrake) {
    run_per_status(node, loop, nodes::kDrakeStatusPeriod);
  } else {
    run_realtime(node, loop);
  }
  node.send_zero_command(nodes::monotonic_seconds());
  log.print(stdout,
            "dmp-planner: stopped in state %s after %lld commands (%lld overruns, %lld "
            "messages rejected)\n",
            to_string(node.planner().output().state), node.commands_sent(), node.overruns(),
            node.rejected());
  return 0;
}

}  // namespace dmpfield::planner_node
