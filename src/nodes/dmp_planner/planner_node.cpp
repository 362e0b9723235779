#include "dmp_planner/planner_node.hpp"

#include <cmath>
#include <cstdio>
#include <optional>

#include "common/channels.hpp"
#include "common/drake_iiwa.hpp"
#include "common/lcm_loop.hpp"
#include "common/log_rate.hpp"
#include "common/message_checks.hpp"
#include "common/obstacle_messages.hpp"
#include "dmpfield/kinematics/arm_overlap.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"

namespace dmpfield::planner_node {
namespace {

void copy_quaternion(const Eigen::Quaterniond& q, double out[4]) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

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

// A gap in the status longer than this restarts the commanded position at the measured one.
constexpr double kDrakeStatusGap = 0.1;  // s

// A status whose utime is further than this after the last one's is refused (a clock that jumps
// ahead: the simulator's utime is its sim time and advances by one status period).
constexpr std::int64_t kMaxStatusJump = 1000000;  // us

// The arm's reach for goals: the shoulder (origin of the second joint's frame, on the first
// joint's axis for the iiwa) and the summed lengths from it to the flange along the chain, an
// upper bound of how far the flange gets from the shoulder.
GoalReach goal_reach(const SerialChain& chain) {
  ChainData data(chain);
  forward_kinematics(chain, data, Eigen::VectorXd::Zero(chain.num_joints()));
  const int shoulder = chain.joint_frame(chain.num_joints() > 1 ? 1 : 0);
  GoalReach reach{frame_pose(data, shoulder).translation(), 0.0};
  for (int f = shoulder + 1; f < chain.num_frames(); ++f) {
    reach.radius +=
        (frame_pose(data, f).translation() - frame_pose(data, f - 1).translation()).norm();
  }
  return reach;
}

}  // namespace

std::int8_t state_code(PlannerState state) {
  // PlannerState is generated from planner_state_t's constants: its codes are theirs.
  static_assert(static_cast<int>(PlannerState::kHolding) == planner_state_t::HOLDING);
  return static_cast<std::int8_t>(state);
}

PlannerNode::PlannerNode(const PlannerConfig& config, lcm::LCM& lcm, nodes::AsyncLog& log,
                         const RobotLink& link)
    : log_(log),
      planner_(make_planner(config)),
      n_(planner_.chain().num_joints()),
      lcm_(lcm),
      link_(link),
      protocol_(config.planner.protocol),
      ticks_per_status_(drake_ticks_per_status(planner_, protocol_)),
      q_(Eigen::VectorXd::Zero(n_)),
      dq_(Eigen::VectorXd::Zero(n_)),
      drake_commander_(planner_.chain().lower_limits(), planner_.chain().upper_limits(),
                       planner_.chain().velocity_limits(), nodes::kDrakeStatusPeriod),
      q_tick_(Eigen::VectorXd::Zero(n_)),
      dq_tick_(Eigen::VectorXd::Zero(n_)),
      overlap_data_(planner_.chain()),
      reach_(goal_reach(planner_.chain())),
      bounds_(config.planner.obstacle_bounds),
      goal_workspace_(config.planner.goal_workspace) {
  command_.num_joints = n_;
  command_.joint_velocity.assign(n_, 0.0);
  command_buffer_.resize(command_.getEncodedSize());
  state_.fault.reserve(256);
  state_.num_links = planner_.chain().num_frames();
  state_.link_clearance.assign(state_.num_links, 1e9);
  state_buffer_.resize(4096);
  status_.joint_position_measured.reserve(n_);
  status_.joint_velocity_estimated.reserve(n_);
  status_.joint_velocity_commanded.reserve(n_);
  status_.joint_torque_measured.reserve(n_);
  obstacles_.obstacles.reserve(ObstacleSet::kCapacity);
  for (std::vector<double>* array :
       {&drake_status_.joint_position_measured, &drake_status_.joint_velocity_estimated,
        &drake_status_.joint_position_commanded, &drake_status_.joint_position_ipo,
        &drake_status_.joint_torque_measured, &drake_status_.joint_torque_commanded,
        &drake_status_.joint_torque_external}) {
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

bool PlannerNode::second_source(double now) const {
  return second_source_time_ >= 0.0 && now - second_source_time_ <= status_timeout_;
}

bool PlannerNode::status_stale(double now) const {
  return have_status_ && now - last_status_time_ > status_timeout_;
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
                            nodes::monotonic_seconds());
      },
      this);
  lcm_.subscribeFunction(
      nodes::kObstaclesChannel,
      +[](Buffer buffer, const std::string&, PlannerNode* node) {
        node->handle_obstacles(buffer->data, static_cast<int>(buffer->data_size),
                               nodes::unix_utime_now());
      },
      this);
  lcm_.subscribeFunction(
      nodes::kPlannerGoalChannel,
      +[](Buffer buffer, const std::string&, PlannerNode* node) {
        node->handle_goal(buffer->data, static_cast<int>(buffer->data_size));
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
  stamp_.stamp(command_);
  publish(link_.command_channel.c_str(), command_, command_buffer_);
  ++commands_sent_;
  publish_state(compute, period_error);
  report(out, compute, period_error);
}

void PlannerNode::report(const PlannerOutput& out, double compute, double period_error) {
  worst_period_error_ = std::max(worst_period_error_, std::fabs(period_error));
  worst_compute_ = std::max(worst_compute_, compute);
  if (out.state != last_state_) {
    log_.print(stdout, "dmp-planner: t = %.3f s: %s -> %s%s%s\n", planner_.clock(),
               to_string(last_state_), to_string(out.state), out.fault[0] != '\0' ? ": " : "",
               out.fault);
    last_state_ = out.state;
  }
  const auto second = static_cast<long long>(std::floor(planner_.clock()));
  if (second > last_report_second_) {
    last_report_second_ = second;
    log_.print(stdout,
               "dmp-planner: t = %.1f s %s phase %.3f, goal %.4f m %.4f rad, clearance %.3f m, "
               "arm %.3f m (link %d)%s, tick %.1f us (max %.1f), |period error| max %.1f us, "
               "overruns %lld\n",
               planner_.clock(), to_string(out.state), out.phase, out.goal_position_error,
               out.goal_orientation_error,
               std::isfinite(out.min_clearance) ? out.min_clearance : -1.0,
               std::isfinite(out.arm_clearance) ? out.arm_clearance : -1.0, out.closest_link,
               out.safety_override ? ", safety override" : "", compute * 1e6, worst_compute_ * 1e6,
               worst_period_error_ * 1e6, overruns_);
    worst_period_error_ = 0.0;
    worst_compute_ = 0.0;
    if (goals_taken_ > goals_logged_) log_goals("latest of the goals taken", false);
    if (rejection_log_.summary_due(planner_.clock())) {
      char counts[768];
      log_.print(stderr,
                 "dmp-planner: t = %.1f s: rejected so far: %s (%lld messages rejected, %lld "
                 "statuses ignored)\n",
                 planner_.clock(), rejection_log_.summary(counts, sizeof(counts)), rejected_,
                 statuses_ignored_);
    }
  }
}

void PlannerNode::publish_state(double compute, double period_error) {
  const PlannerOutput& out = planner_.output();
  state_.utime = status_utime_;
  state_.phase = out.phase;
  state_.time = out.time;
  state_.state = state_code(out.state);
  if (state_.fault != out.fault) state_.fault = out.fault;
  for (int i = 0; i < 3; ++i) {
    state_.desired_position[i] = out.desired_position[i];
    state_.measured_position[i] = out.measured_position[i];
    state_.coupling[i] = out.coupling[i];
  }
  copy_quaternion(out.desired_orientation, state_.desired_orientation);
  copy_quaternion(out.measured_orientation, state_.measured_orientation);
  for (int i = 0; i < 6; ++i) state_.desired_velocity[i] = out.desired_velocity[i];
  state_.min_clearance = std::isfinite(out.min_clearance) ? out.min_clearance : 1e9;
  state_.goal_position_error = out.goal_position_error;
  state_.goal_orientation_error = out.goal_orientation_error;
  state_.num_obstacles = out.num_obstacles;
  state_.tick_compute_us = compute * 1e6;
  state_.period_error_us = period_error * 1e6;
  state_.overruns = overruns_;
  state_.commands_sent = commands_sent_;
  state_.messages_rejected = rejected_;
  state_.arm_clearance = std::isfinite(out.arm_clearance) ? out.arm_clearance : 1e9;
  state_.closest_link = static_cast<std::int8_t>(out.closest_link);
  for (int f = 0; f < state_.num_links; ++f) {
    state_.link_clearance[f] = std::isfinite(out.link_clearance[f]) ? out.link_clearance[f] : 1e9;
  }
  state_.safety_override = out.safety_override ? 1 : 0;
  state_.arm_constraints = out.arm_constraints;
  state_.flange_deviation = out.flange_deviation;
  state_.statuses_ignored = statuses_ignored_;
  publish(nodes::kPlannerStateChannel, state_, state_buffer_);
}

template <class Message>
void PlannerNode::publish(const char* channel, const Message& message,
                          std::vector<std::uint8_t>& buffer) {
  const int size = message.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
  if (size < 0 || lcm_.publish(channel, buffer.data(), size) != 0) {
    if (nodes::should_log(++publish_failures_)) {
      log_.print(stderr, "dmp-planner: publishing %s failed (%lld times)\n", channel,
                 publish_failures_);
    }
  }
}

void PlannerNode::send_zero_command(double now) {
  if (protocol_ == RobotProtocol::kDrake) {
    if (!drake_commander_.started()) return;  // nothing was commanded: the arm holds anyway
    for (int j = 0; j < n_; ++j)
      drake_command_.joint_position[j] = drake_commander_.last_command()[j];
    drake_command_.utime = status_utime_;
    publish(link_.command_channel.c_str(), drake_command_, drake_command_buffer_);
    return;
  }
  for (int j = 0; j < n_; ++j) command_.joint_velocity[j] = 0.0;
  command_.utime = std::llround((now - clock_origin_) * 1e6);
  command_.status_utime = status_utime_;
  stamp_.stamp(command_);
  publish(link_.command_channel.c_str(), command_, command_buffer_);
}

void PlannerNode::publish_obstacles(std::int64_t unix_utime) {
  const ObstacleSet& set = planner_.obstacles();
  int count = 0;
  for (int slot = 0; slot < ObstacleSet::kCapacity; ++slot) {
    if (!set.active(slot)) continue;
    const Obstacle o = set.at(slot, planner_.clock());
    obstacle_t& entry = planner_obstacles_.obstacles[count++];
    entry.id = set.id(slot);
    entry.action = obstacle_t::ADD_OR_UPDATE;
    for (int i = 0; i < 3; ++i) {
      entry.position[i] = i < o.position.size() ? o.position[i] : 0.0;
      entry.velocity[i] = i < o.velocity.size() ? o.velocity[i] : 0.0;
    }
    entry.radius = o.radius;
    entry.field =
        o.field == FieldType::kStatic ? obstacle_t::FIELD_STATIC : obstacle_t::FIELD_DYNAMIC;
    entry.lambda_ = o.lambda;
    entry.beta = o.beta;
    entry.eta = o.eta;
    entry.influence = o.influence;
    entry.lifetime = 0.0;
  }
  planner_obstacles_.num_obstacles = count;
  planner_obstacles_.utime = unix_utime;
  stamp_.stamp(planner_obstacles_);
  publish(nodes::kPlannerObstaclesChannel, planner_obstacles_, planner_obstacles_buffer_);
}

template <class Reason>
void PlannerNode::reject(const char* channel, int kind, std::int64_t sender_id, Reason reason) {
  const long long count = kind == kStatusNotAfter ? ++statuses_ignored_ : ++rejected_;
  if (rejection_log_.count(kind, sender_id)) {
    log_.print(stderr, "dmp-planner: %s %s: %s (%lld of this kind, %lld %s so far)\n",
               kind == kStatusNotAfter ? "ignored" : "rejected", channel, reason().c_str(),
               rejection_log_.total(kind), count, kind == kStatusNotAfter ? "ignored" : "rejected");
  }
}

void PlannerNode::handle_status(const void* data, int size, double now) {
  if (protocol_ == RobotProtocol::kDrake) {
    handle_drake_status(data, size, now);
    return;
  }
  const nodes::MessageCheck check = nodes::receive_iiwa_status(data, size, n_, status_);
  const char* channel = link_.status_channel.c_str();
  if (!check.ok()) {
    reject(channel, kStatusInvalid, 0, [&] { return nodes::describe_received(check, data, size); });
    return;
  }
  // The source is checked first and committed only once the status is used: a status refused
  // for its utime (a forgery with the simulator's id and a higher sequence) leaves the followed
  // sequence as it was.
  const nodes::SourceVerdict source =
      status_source_.check(status_.sender_id, status_.sequence, now);
  if (source != nodes::SourceVerdict::kAccepted) {
    if (source == nodes::SourceVerdict::kOtherSender) {
      if (!second_source(now)) {
        std::snprintf(second_source_reason_, sizeof(second_source_reason_),
                      "two sources of %s (ids %lld, %lld)", channel,
                      static_cast<long long>(status_source_.id()),
                      static_cast<long long>(status_.sender_id));
        log_.print(stderr, "dmp-planner: %s: holding until only one is heard for %g s\n",
                   second_source_reason_, status_timeout_);
      }
      second_source_time_ = now;
    }
    const int kind = source == nodes::SourceVerdict::kOtherSender ? kStatusSecondSource
                     : source == nodes::SourceVerdict::kReplay    ? kStatusReplay
                                                                  : kStatusNoSender;
    reject(channel, kind, status_.sender_id, [&] {
      return nodes::describe(source, status_.sender_id, status_.sequence, status_source_.id(),
                             status_source_.last_sequence());
    });
    return;
  }
  // After a hold any utime is taken: the simulator may have restarted, its clock from 0.
  const bool holding = planner_.output().state == PlannerState::kHolding;
  if (have_status_ && !holding && status_.utime > status_utime_ + kMaxStatusJump) {
    reject(channel, kStatusTimeJump, status_.sender_id, [&] {
      return "utime " + std::to_string(status_.utime) + " more than " +
             std::to_string(kMaxStatusJump / 1000000) + " s after the last status's " +
             std::to_string(status_utime_);
    });
    return;
  }
  // Older than (or as old as) the last status used: stale, reordered or duplicated.
  if (have_status_ && !holding && status_.utime <= status_utime_) {
    reject(channel, kStatusNotAfter, status_.sender_id, [&] {
      return "utime " + std::to_string(status_.utime) + " not after the last one's " +
             std::to_string(status_utime_);
    });
    return;
  }
  status_source_.commit(status_.sender_id, status_.sequence, now);
  for (int j = 0; j < n_; ++j) {
    q_[j] = status_.joint_position_measured[j];
    dq_[j] = status_.joint_velocity_estimated[j];
  }
  status_utime_ = status_.utime;
  last_status_time_ = now;
  have_status_ = true;
  pending_status_ = true;
}

void PlannerNode::handle_drake_status(const void* data, int size, double now) {
  const nodes::MessageCheck check = nodes::receive_drake_iiwa_status(data, size, n_, drake_status_);
  if (!check.ok()) {
    reject(link_.status_channel.c_str(), kStatusInvalid, 0,
           [&] { return nodes::describe_received(check, data, size); });
    return;
  }
  const bool gap = now - last_status_time_ > kDrakeStatusGap;
  // Not after the last status used (reordered or duplicated): ignored, as with the dmpfield
  // protocol; after a gap any utime is taken (a restarted driver).
  if (have_status_ && !gap && drake_status_.utime <= status_utime_) {
    reject(link_.status_channel.c_str(), kStatusNotAfter, 0, [&] {
      return "utime " + std::to_string(drake_status_.utime) + " not after the last one's " +
             std::to_string(status_utime_);
    });
    return;
  }
  for (int j = 0; j < n_; ++j) {
    q_[j] = drake_status_.joint_position_measured[j];
    dq_[j] = drake_status_.joint_velocity_estimated[j];
  }
  if (!drake_commander_.started() || gap) {
    if (drake_commander_.started()) {
      log_.print(stderr,
                 "dmp-planner: no status for %.3f s: commanding from the measured pose again "
                 "(%lld times)\n",
                 now - last_status_time_, ++drake_restarts_);
    }
    drake_commander_.restart(q_);
  }
  status_utime_ = drake_status_.utime;
  last_status_time_ = now;
  have_status_ = true;
  pending_status_ = true;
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
  publish(link_.command_channel.c_str(), drake_command_, drake_command_buffer_);
  ++commands_sent_;
  publish_state(compute, period_error);
  report(planner_.output(), compute, period_error);
}

// The planner's obstacles as the table apply_obstacles updates, with the overlap rule of the
// simulator (arm_overlap.hpp) at the latest measured pose: a sphere overlapping a link is
// refused (kOverlaps). Before the first status the pose is unknown and nothing is refused.
struct PlannerNode::ObstacleTable {
  PlannerNode& node;
  ObstacleUpdate update(int id, const Obstacle& obstacle, double lifetime, double now) {
    if (node.have_status_ && obstacle.position.size() == 3) {
      forward_kinematics(node.planner_.chain(), node.overlap_data_, node.q_);
      node.overlap_ = arm_overlap(node.planner_.chain(), node.overlap_data_, obstacle.position,
                                  obstacle.radius);
      if (node.overlap_.overlaps()) return ObstacleUpdate::kOverlaps;
    }
    return node.planner_.obstacles().update(id, obstacle, lifetime, now);
  }
  void remove(int id) { node.planner_.obstacles().remove(id); }
  std::string refusal(ObstacleUpdate update) const {
    if (update != ObstacleUpdate::kOverlaps) return to_string(update);
    return describe(node.planner_.chain(), node.overlap_);
  }
};

void PlannerNode::handle_obstacles(const void* data, int size, std::int64_t unix_utime) {
  const nodes::MessageCheck framing = nodes::receive_obstacles(data, size, obstacles_);
  if (!framing.ok()) {
    reject(nodes::kObstaclesChannel, obstacle_kind(nodes::ObstacleRefusal::kInvalid), 0,
           [&framing] { return nodes::describe(framing); });
    return;
  }
  ObstacleTable table{*this};
  nodes::apply_obstacles(
      obstacles_, unix_utime, planner_.clock(), planner_.obstacle_defaults(), bounds_, table,
      owners_, [this](nodes::ObstacleRefusal refusal, auto reason) {
        reject(nodes::kObstaclesChannel, obstacle_kind(refusal), obstacles_.sender_id, reason);
      });
}

void PlannerNode::handle_goal(const void* data, int size) {
  const char* channel = nodes::kPlannerGoalChannel;
  const nodes::MessageCheck check = nodes::receive_planner_goal(data, size, goal_);
  if (!check.ok()) {
    reject(channel, kGoalInvalid, 0, [&check] { return nodes::describe(check); });
    return;
  }
  const Eigen::Vector3d position(goal_.position[0], goal_.position[1], goal_.position[2]);
  const double from_shoulder = (position - reach_.shoulder).norm();
  if (from_shoulder > reach_.radius) {
    reject(channel, kGoalReach, goal_.sender_id, [&] {
      char text[160];
      std::snprintf(text, sizeof(text),
                    "position [%g, %g, %g] is %.3f m from the shoulder, beyond the arm's reach "
                    "%.3f m",
                    position.x(), position.y(), position.z(), from_shoulder, reach_.radius);
      return std::string(text);
    });
    return;
  }
  for (int i = 0; i < 3; ++i) {
    if (!(position[i] >= goal_workspace_.min[i] && position[i] <= goal_workspace_.max[i])) {
      reject(channel, kGoalWorkspace, goal_.sender_id, [&] {
        char text[160];
        std::snprintf(text, sizeof(text),
                      "position[%d] = %g: outside the goal workspace [%g, %g] "
                      "(planner.goal_workspace)",
                      i, position[i], goal_workspace_.min[i], goal_workspace_.max[i]);
        return std::string(text);
      });
      return;
    }
  }
  std::optional<Eigen::Quaterniond> orientation;
  if (goal_.has_orientation) {
    orientation = Eigen::Quaterniond(goal_.orientation[0], goal_.orientation[1],
                                     goal_.orientation[2], goal_.orientation[3])
                      .normalized();
  }
  if (planner_.set_goal(position, orientation) != Status::kOk) {
    reject(channel, kGoalMode, goal_.sender_id,
           [] { return std::string("the planner's mode does not take this goal"); });
    return;
  }
  // Rapid goal changes are all taken at once; the log names a goal after a quiet second, and
  // the goals taken since in the next progress line (report, once a second).
  ++goals_taken_;
  latest_goal_ = position;
  if (last_goal_line_ < 0.0 || planner_.clock() - last_goal_line_ >= kGoalLinePeriod) {
    log_goals("new goal", orientation.has_value());
  }
}

void PlannerNode::log_goals(const char* what, bool with_orientation) {
  last_goal_line_ = planner_.clock();
  log_.print(stdout,
             "dmp-planner: t = %.3f s: %s [%.4f, %.4f, %.4f]%s (goals taken: %lld, %lld since the "
             "last line)\n",
             planner_.clock(), what, latest_goal_.x(), latest_goal_.y(), latest_goal_.z(),
             with_orientation ? " with orientation" : "", goals_taken_,
             goals_taken_ - goals_logged_);
  goals_logged_ = goals_taken_;
}

}  // namespace dmpfield::planner_node
