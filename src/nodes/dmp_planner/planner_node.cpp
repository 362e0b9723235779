// SPDX-License-Identifier: BSD-3-Clause
#include "dmp_planner/planner_node.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include "common/channels.hpp"
#include "common/drake_iiwa.hpp"
#include "common/lcm_loop.hpp"
#include "dmp_planner/planner_node_impl.hpp"

namespace dmpfield::planner_node {
namespace {

// Planner ticks per Drake status period; throws when the rate does not divide it.
int drake_ticks_per_status(const Planner& planner, RobotProtocol protocol) {
  if (protocol != RobotProtocol::kDrake) return 1;
  const double ticks = nodes::kDrakeStatusPeriod / planner.period();
  if (ticks < 1.0 - 1e-9 || std::fabs(ticks - std::round(ticks)) > 1e-6) {
    throw std::invalid_argument("planner.rate = " + std::to_string(1.0 / planner.period()) +
                                ": expected a multiple of 200 Hz with planner.protocol drake "
                                "(a status every 5 ms)");
  }
  return static_cast<int>(std::lround(ticks));
}

}  // namespace

PlannerNode::PlannerNode(const PlannerConfig& config, lcm::LCM& lcm, nodes::AsyncLog& log,
                         const RobotLink& link, std::shared_ptr<const nodes::MessageKey> key)
    : log_(log),
      planner_(make_planner(config)),
      n_(planner_.chain().num_joints()),
      lcm_(lcm),
      link_(link),
      protocol_(config.planner.protocol),
      ticks_per_status_(drake_ticks_per_status(planner_, protocol_)),
      q_(Eigen::VectorXd::Zero(n_)),
      dq_(Eigen::VectorXd::Zero(n_)),
      bus_(lcm, log, "dmp-planner", std::move(key)),
      rejections_(log, "dmp-planner", kRejectionNames, kRejectionKinds, kAuthFirst),
      status_in_(rejections_, link.status_channel, rejected_, kStatusInvalid, bus_.key(), false,
                 n_),
      drake_status_in_(rejections_, link.status_channel, rejected_, kStatusInvalid, nullptr, false,
                       n_),
      obstacles_in_(rejections_, nodes::kObstaclesChannel, rejected_,
                    obstacle_kind(nodes::ObstacleRefusal::kInvalid), bus_.key(), true),
      goal_in_(rejections_, nodes::kPlannerGoalChannel, rejected_, kGoalInvalid, bus_.key(), true),
      drake_commander_(planner_.chain().lower_limits(), planner_.chain().upper_limits(),
                       planner_.chain().velocity_limits(), nodes::kDrakeStatusPeriod),
      q_tick_(Eigen::VectorXd::Zero(n_)),
      dq_tick_(Eigen::VectorXd::Zero(n_)),
      overlap_data_(planner_.chain()),
      reach_(goal_reach(planner_.chain())),
      bounds_(config.planner.obstacle_bounds),
      goal_workspace_(config.planner.goal_workspace) {
  if (bus_.keyed() && protocol_ == RobotProtocol::kDrake) {
    throw std::invalid_argument(nodes::kDrakeKeyRefusal);
  }
  command_.num_joints = n_;
  command_.joint_velocity.assign(n_, 0.0);
  command_buffer_.resize(command_.getEncodedSize());
  state_.fault.reserve(256);
  state_.num_links = planner_.chain().num_frames();
  state_.link_clearance.assign(state_.num_links, kNoObstacle);
  state_buffer_.resize(4096);
  iiwa_status_t& status = status_in_.message();
  status.joint_position_measured.reserve(n_);
  status.joint_velocity_estimated.reserve(n_);
  status.joint_velocity_commanded.reserve(n_);
  status.joint_torque_measured.reserve(n_);
  obstacles_in_.message().obstacles.reserve(ObstacleSet::kCapacity);
  ::drake::lcmt_iiwa_status& drake_status = drake_status_in_.message();
  for (std::vector<double>* array :
       {&drake_status.joint_position_measured, &drake_status.joint_velocity_estimated,
        &drake_status.joint_position_commanded, &drake_status.joint_position_ipo,
        &drake_status.joint_torque_measured, &drake_status.joint_torque_commanded,
        &drake_status.joint_torque_external}) {
    array->reserve(n_);
  }
  drake_command_.num_joints = n_;
  drake_command_.joint_position.assign(n_, 0.0);
  drake_command_.num_torques = 0;
  drake_command_buffer_.resize(drake_command_.getEncodedSize());
  planner_obstacles_.num_obstacles = ObstacleSet::kCapacity;
  planner_obstacles_.obstacles.assign(ObstacleSet::kCapacity, obstacle_t{});
  planner_obstacles_buffer_.resize(planner_obstacles_.getEncodedSize());
  set_status_timeout(planner_.status_timeout());
}

void PlannerNode::set_status_timeout(double seconds) {
  status_timeout_ = seconds;
  char reason[64];
  std::snprintf(reason, sizeof(reason), "no IIWA_STATUS for %g s", seconds);
  hold_reason_ = reason;
  status_source_.set_release_after(seconds);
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
  if (status_stale(now)) {
    hold(now, 0.0, hold_reason_.c_str());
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

void PlannerNode::tick(double now, double period_error) {
  if (protocol_ == RobotProtocol::kDrake) {
    drake_tick(period_error);
    return;
  }
  pending_status_ = false;
  if (status_stale(now)) {
    hold(now, period_error, hold_reason_.c_str());
    return;
  }
  if (second_source(now)) {
    // Two simulators (or a forger) publish statuses: which pose is the arm's is unknown. Hold,
    // answering the followed source's statuses with zero velocity (a lockstep simulator steps
    // on at once), until no second source was heard for status_timeout.
    hold(now, period_error, second_source_reason_);
    send_zero_command(now);
    return;
  }
  const double start = nodes::monotonic_seconds();
  const PlannerOutput& out = planner_.tick(q_, dq_);
  const double compute = nodes::monotonic_seconds() - start;
  for (int j = 0; j < n_; ++j) command_.joint_velocity[j] = out.joint_velocity[j];
  command_.utime = std::llround((now - clock_origin_) * 1e6);
  command_.status_utime = status_utime_;
  bus_.publish(link_.command_channel.c_str(), command_, command_buffer_);
  ++commands_sent_;
  publish_state(compute, period_error);
  report(out, compute, period_error);
}

void PlannerNode::drake_tick(double period_error) {
  pending_status_ = false;
  const double start = nodes::monotonic_seconds();
  const double dt = planner_.period();
  q_tick_ = q_;
  dq_tick_ = dq_;
  for (int k = 0; k < ticks_per_status_; ++k) {
    const PlannerOutput& out = planner_.tick(q_tick_, dq_tick_);
    drake_commander_.integrate(out.joint_velocity, dt);
    q_tick_ += out.joint_velocity * dt;
    dq_tick_ = out.joint_velocity;
  }
  const double compute = nodes::monotonic_seconds() - start;
  const int limited = drake_commander_.finish(drake_command_.joint_position.data());
  if (limited > 0 && nodes::should_log(++drake_limited_)) {
    log_.print(stderr,
               "dmp-planner: limited %d joint positions of a command to one status period of the "
               "velocity limits or to the joint limits minus 1 degree (%lld commands so far)\n",
               limited, drake_limited_);
  }
  drake_command_.utime = status_utime_;  // as Drake's plan runners: the answered status's utime
  bus_.publish(link_.command_channel.c_str(), drake_command_, drake_command_buffer_);
  ++commands_sent_;
  publish_state(compute, period_error);
  report(planner_.output(), compute, period_error);
}

}  // namespace dmpfield::planner_node
