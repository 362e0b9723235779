// SPDX-License-Identifier: BSD-3-Clause
#include "dmp_planner/planner_node.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "common/channels.hpp"
#include "common/lcm_loop.hpp"
#include "dmp_planner/planner_rejections.hpp"

namespace dmpfield::planner_node {
namespace {

NodeWiring wiring(nodes::Publisher& bus, nodes::AsyncLog& log, nodes::Rejections& rejections,
                  Refusals& refusals, const RobotLink& link) {
  return NodeWiring{bus, log, rejections, refusals, link.status_channel, link.command_channel};
}

}  // namespace

PlannerNode::PlannerNode(const PlannerConfig& config, lcm::LCM& lcm, nodes::AsyncLog& log,
                         const RobotLink& link, std::shared_ptr<const nodes::MessageKey> key)
    : log_(log),
      planner_(make_planner(config)),
      lcm_(lcm),
      link_(link),
      bus_(lcm, log, "dmp-planner", std::move(key)),
      rejections_(log, "dmp-planner", kRejectionNames, kRejectionKinds, kAuthFirst),
      feed_(planner_.chain().num_joints()),
      arm_(make_arm_link(config.planner.protocol, planner_,
                         wiring(bus_, log, rejections_, refusals_, link_))),
      goals_(wiring(bus_, log, rejections_, refusals_, link_), planner_,
             config.planner.goal_workspace),
      obstacles_(wiring(bus_, log, rejections_, refusals_, link_), planner_,
                 config.planner.obstacle_bounds),
      outbox_(planner_),
      detour_(planner_.chain(), config.planner, log) {
  set_status_timeout(planner_.status_timeout());
}

void PlannerNode::set_status_timeout(double seconds) {
  feed_.set_timeout(seconds);
  arm_->set_status_timeout(seconds);
}

std::int64_t PlannerNode::command_utime(double now) const {
  return std::llround((now - clock_origin_) * 1e6);
}

void PlannerNode::hold(double now, double period_error, const char* reason) {
  const bool was_holding = planner_.output().state == PlannerState::kHolding;
  const PlannerOutput& out = planner_.hold(reason);
  // Entering: one zero-velocity command, so that an arm whose commands still arrive stops now
  // rather than at its own watchdog's expiry; nothing more until a status comes.
  if (!was_holding && out.state == PlannerState::kHolding) send_zero_command(now);
  publish_state(0.0, period_error);
  report(out, 0.0, period_error);
}

void PlannerNode::idle(double now) {
  if (feed_.stale(now)) {
    hold(now, 0.0, feed_.hold_reason());
  } else {
    publish_state(0.0, 0.0);
  }
}

void PlannerNode::subscribe() {
  using Buffer = const lcm::ReceiveBuffer*;
  lcm_.subscribeFunction(
      link_.status_channel,
      +[](Buffer buffer, const std::string&, PlannerNode* node) {
        node->handle_status(buffer->data, static_cast<int>(buffer->data_size),
                            nodes::monotonic_seconds(), nodes::arrival_utime(buffer));
      },
      this);
  lcm_.subscribeFunction(
      nodes::kObstaclesChannel,
      +[](Buffer buffer, const std::string&, PlannerNode* node) {
        node->handle_obstacles(buffer->data, static_cast<int>(buffer->data_size),
                               nodes::arrival_utime(buffer));
      },
      this);
  lcm_.subscribeFunction(
      nodes::kPlannerGoalChannel,
      +[](Buffer buffer, const std::string&, PlannerNode* node) {
        node->handle_goal(buffer->data, static_cast<int>(buffer->data_size),
                          nodes::arrival_utime(buffer));
      },
      this);
}

void PlannerNode::handle_status(const void* data, int size, double now,
                                std::int64_t arrival_utime) {
  const std::int64_t receipt = arrival_utime > 0 ? arrival_utime : nodes::unix_utime_now();
  arm_->receive(data, size, now, receipt, planner_, feed_);
}

void PlannerNode::handle_obstacles(const void* data, int size, std::int64_t unix_utime) {
  obstacles_.receive(data, size, unix_utime, planner_, feed_);
}

void PlannerNode::handle_goal(const void* data, int size, std::int64_t arrival_utime) {
  const std::int64_t receipt = arrival_utime > 0 ? arrival_utime : nodes::unix_utime_now();
  goals_.receive(data, size, receipt, planner_);
}

void PlannerNode::tick(double now, double period_error) {
  feed_.answered();
  const char* reason = nullptr;
  switch (arm_->gate(now, feed_, &reason)) {
    case TickGate::kHold:
      hold(now, period_error, reason);
      return;
    case TickGate::kHoldAnswering:
      hold(now, period_error, reason);
      send_zero_command(now);
      return;
    case TickGate::kTick:
      break;
  }
  const double compute = arm_->tick(planner_, feed_, command_utime(now));
  ++counts_.commands_sent;
  publish_state(compute, period_error);
  report(planner_.output(), compute, period_error);
  detour_.exchange(planner_);  // after the command went out; never blocks
}

void PlannerNode::send_zero_command(double now) { arm_->send_zero(feed_, command_utime(now)); }

}  // namespace dmpfield::planner_node
