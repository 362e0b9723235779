#include "dmp_planner/planner_node.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/async_log.hpp"
#include "common/channels.hpp"
#include "common/lcm_loop.hpp"
#include "common/log_rate.hpp"
#include "common/message_checks.hpp"
#include "dmpfield/iiwa_command_t.hpp"
#include "dmpfield/iiwa_status_t.hpp"
#include "dmpfield/obstacles_t.hpp"
#include "dmpfield/planner/planner.hpp"
#include "dmpfield/planner_goal_t.hpp"
#include "dmpfield/planner_state_t.hpp"

namespace dmpfield::planner_node {
namespace {

constexpr double kStatusTimeout = 0.1;       // s without IIWA_STATUS before ticks pause (realtime)
constexpr double kWaitingStatePeriod = 0.1;  // s between PLANNER_STATE messages while waiting

std::int8_t state_code(PlannerState state) {
  switch (state) {
    case PlannerState::kWaiting:
      return planner_state_t::WAITING;
    case PlannerState::kApproaching:
      return planner_state_t::APPROACHING;
    case PlannerState::kRunning:
      return planner_state_t::RUNNING;
    case PlannerState::kDone:
      return planner_state_t::DONE;
    case PlannerState::kFault:
      return planner_state_t::FAULT;
  }
  return planner_state_t::FAULT;
}

// A positive finite gain from a message, or the default (NaN or <= 0 select it).
double gain_or(double value, double fallback) {
  return std::isfinite(value) && value > 0.0 ? value : fallback;
}

void copy_quaternion(const Eigen::Quaterniond& q, double out[4]) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

class PlannerNode {
 public:
  PlannerNode(const PlannerConfig& config, const Options& options,
              const nodes::StopSignals& signals)
      : options_(options),
        planner_(config),
        n_(planner_.chain().num_joints()),
        lcm_(options.lcm_url),
        loop_(lcm_, signals),
        q_(Eigen::VectorXd::Zero(n_)),
        dq_(Eigen::VectorXd::Zero(n_)) {
    command_.num_joints = n_;
    command_.joint_velocity.assign(n_, 0.0);
    command_buffer_.resize(command_.getEncodedSize());
    state_.fault.reserve(256);
    state_buffer_.resize(4096);
    status_.joint_position_measured.reserve(n_);
    status_.joint_velocity_estimated.reserve(n_);
    status_.joint_velocity_commanded.reserve(n_);
    status_.joint_torque_measured.reserve(n_);
    obstacles_.obstacles.reserve(ObstacleSet::kCapacity);
    lcm_.subscribe(nodes::kIiwaStatusChannel, &PlannerNode::on_status, this);
    lcm_.subscribe(nodes::kObstaclesChannel, &PlannerNode::on_obstacles, this);
    lcm_.subscribe(nodes::kPlannerGoalChannel, &PlannerNode::on_goal, this);
  }

  void run() {
    log_.print(
        stdout,
        "dmp-planner: %s, %d joints, %g Hz, tau %.3f s, %s mode, %d obstacle(s) configured\n",
        options_.config_path.c_str(), n_, 1.0 / planner_.period(), planner_.tau(),
        options_.lockstep ? "lockstep" : "realtime", planner_.obstacles().size());
    start_wall_ = nodes::monotonic_seconds();
    if (options_.lockstep) {
      run_lockstep();
    } else {
      run_realtime();
    }
    send_zero_command();
    log_.print(stdout,
               "dmp-planner: stopped in state %s after %lld commands (%lld overruns, %lld "
               "messages rejected)\n",
               to_string(planner_.output().state), commands_sent_, overruns_, rejected_);
  }

 private:
  void run_realtime() {
    const double period = planner_.period();
    double deadline = nodes::monotonic_seconds() + period;
    double last_waiting_state = 0.0;
    while (!nodes::StopSignals::requested()) {
      loop_.handle_until(deadline);
      if (nodes::StopSignals::requested()) break;
      const double start = nodes::monotonic_seconds();
      const bool fresh = have_status_ && start - last_status_wall_ < kStatusTimeout;
      if (fresh) {
        const double period_error = last_tick_wall_ > 0.0 ? start - last_tick_wall_ - period : 0.0;
        last_tick_wall_ = start;
        tick(start, period_error);
      } else {
        last_tick_wall_ = 0.0;
        if (start - last_waiting_state > kWaitingStatePeriod) {
          last_waiting_state = start;
          publish_state(0.0, 0.0);
        }
      }
      deadline += period;
      const double end = nodes::monotonic_seconds();
      if (end > deadline) {
        ++overruns_;
        deadline = end + period;
      }
    }
  }

  void run_lockstep() {
    double last_waiting_state = 0.0;
    while (!nodes::StopSignals::requested()) {
      loop_.handle_until(nodes::monotonic_seconds() + kWaitingStatePeriod,
                         [this] { return pending_status_; });
      const double now = nodes::monotonic_seconds();
      if (pending_status_) {
        pending_status_ = false;
        tick(now, 0.0);
      } else if (now - last_waiting_state > kWaitingStatePeriod) {
        last_waiting_state = now;
        publish_state(0.0, 0.0);
      }
    }
  }

  void tick(double start, double period_error) {
    const PlannerOutput& out = planner_.tick(q_, dq_);
    const double compute = nodes::monotonic_seconds() - start;
    for (int j = 0; j < n_; ++j) command_.joint_velocity[j] = out.joint_velocity[j];
    command_.utime = wall_utime(start);
    command_.status_utime = status_utime_;
    publish(nodes::kIiwaCommandChannel, command_, command_buffer_);
    ++commands_sent_;
    publish_state(compute, period_error);
    report(out, compute, period_error);
  }

  void report(const PlannerOutput& out, double compute, double period_error) {
    worst_period_error_ = std::max(worst_period_error_, std::fabs(period_error));
    worst_compute_ = std::max(worst_compute_, compute);
    if (out.state != last_state_) {
      log_.print(stdout, "dmp-planner: t = %.3f s: %s -> %s%s%s\n", planner_.clock(),
                 to_string(last_state_), to_string(out.state),
                 out.state == PlannerState::kFault ? ": " : "", out.fault);
      last_state_ = out.state;
    }
    const auto second = static_cast<long long>(std::floor(planner_.clock()));
    if (second > last_report_second_) {
      last_report_second_ = second;
      log_.print(stdout,
                 "dmp-planner: t = %.1f s %s phase %.3f, goal %.4f m %.4f rad, clearance %.3f m, "
                 "tick %.1f us (max %.1f), |period error| max %.1f us, overruns %lld\n",
                 planner_.clock(), to_string(out.state), out.phase, out.goal_position_error,
                 out.goal_orientation_error,
                 std::isfinite(out.min_clearance) ? out.min_clearance : -1.0, compute * 1e6,
                 worst_compute_ * 1e6, worst_period_error_ * 1e6, overruns_);
      worst_period_error_ = 0.0;
      worst_compute_ = 0.0;
    }
  }

  void publish_state(double compute, double period_error) {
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
    publish(nodes::kPlannerStateChannel, state_, state_buffer_);
  }

  template <class Message>
  void publish(const char* channel, const Message& message, std::vector<std::uint8_t>& buffer) {
    const int size = message.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
    if (size < 0 || lcm_.publish(channel, buffer.data(), size) != 0) {
      if (nodes::should_log(++publish_failures_)) {
        log_.print(stderr, "dmp-planner: publishing %s failed (%lld times)\n", channel,
                   publish_failures_);
      }
    }
  }

  void send_zero_command() {
    for (int j = 0; j < n_; ++j) command_.joint_velocity[j] = 0.0;
    command_.utime = wall_utime(nodes::monotonic_seconds());
    command_.status_utime = status_utime_;
    publish(nodes::kIiwaCommandChannel, command_, command_buffer_);
  }

  std::int64_t wall_utime(double wall) const { return std::llround((wall - start_wall_) * 1e6); }

  template <class Reason>
  void reject(const char* channel, Reason reason) {
    if (nodes::should_log(++rejected_)) {
      log_.print(stderr, "dmp-planner: rejected %s: %s (%lld rejected so far)\n", channel,
                 reason().c_str(), rejected_);
    }
  }

  void on_status(const lcm::ReceiveBuffer* buffer, const std::string&) {
    const nodes::MessageCheck check =
        nodes::receive_iiwa_status(buffer->data, static_cast<int>(buffer->data_size), n_, status_);
    if (!check.ok()) {
      reject(nodes::kIiwaStatusChannel, [&check] { return nodes::describe(check); });
      return;
    }
    for (int j = 0; j < n_; ++j) {
      q_[j] = status_.joint_position_measured[j];
      dq_[j] = status_.joint_velocity_estimated[j];
    }
    status_utime_ = status_.utime;
    last_status_wall_ = nodes::monotonic_seconds();
    have_status_ = true;
    pending_status_ = true;
  }

  void on_obstacles(const lcm::ReceiveBuffer* buffer, const std::string&) {
    const nodes::MessageCheck framing =
        nodes::receive_obstacles(buffer->data, static_cast<int>(buffer->data_size), obstacles_);
    if (!framing.ok()) {
      reject(nodes::kObstaclesChannel, [&framing] { return nodes::describe(framing); });
      return;
    }
    ObstacleSet& set = planner_.obstacles();
    for (int i = 0; i < obstacles_.num_obstacles; ++i) {
      const obstacle_t& entry = obstacles_.obstacles[i];
      const nodes::MessageCheck check = nodes::check_obstacle(entry);
      const auto where = [i, &entry] {
        return "entry " + std::to_string(i) + " (id " + std::to_string(entry.id) + "): ";
      };
      if (!check.ok()) {
        reject(nodes::kObstaclesChannel, [&] { return where() + nodes::describe(check); });
        continue;
      }
      if (entry.action == obstacle_t::REMOVE_ALL) {
        set.remove_all_live();
        continue;
      }
      if (entry.action == obstacle_t::REMOVE) {
        set.remove(entry.id);
        continue;
      }
      Obstacle obstacle = planner_.obstacle_defaults();
      obstacle.position = Eigen::Vector3d(entry.position[0], entry.position[1], entry.position[2]);
      obstacle.velocity = Eigen::Vector3d(entry.velocity[0], entry.velocity[1], entry.velocity[2]);
      obstacle.radius = entry.radius;
      if (entry.field == obstacle_t::FIELD_DYNAMIC) obstacle.field = FieldType::kDynamic;
      if (entry.field == obstacle_t::FIELD_STATIC) obstacle.field = FieldType::kStatic;
      obstacle.lambda = gain_or(entry.lambda_, obstacle.lambda);
      obstacle.beta = gain_or(entry.beta, obstacle.beta);
      obstacle.eta = gain_or(entry.eta, obstacle.eta);
      obstacle.influence = gain_or(entry.influence, obstacle.influence);
      const ObstacleUpdate result =
          set.update(entry.id, obstacle, entry.lifetime, planner_.clock());
      if (result == ObstacleUpdate::kInvalid || result == ObstacleUpdate::kFull) {
        reject(nodes::kObstaclesChannel, [&] { return where() + to_string(result); });
      }
    }
  }

  void on_goal(const lcm::ReceiveBuffer* buffer, const std::string&) {
    const nodes::MessageCheck check =
        nodes::receive_planner_goal(buffer->data, static_cast<int>(buffer->data_size), goal_);
    if (!check.ok()) {
      reject(nodes::kPlannerGoalChannel, [&check] { return nodes::describe(check); });
      return;
    }
    const Eigen::Vector3d position(goal_.position[0], goal_.position[1], goal_.position[2]);
    std::optional<Eigen::Quaterniond> orientation;
    if (goal_.has_orientation) {
      orientation = Eigen::Quaterniond(goal_.orientation[0], goal_.orientation[1],
                                       goal_.orientation[2], goal_.orientation[3])
                        .normalized();
    }
    if (planner_.set_goal(position, orientation) != Status::kOk) {
      reject(nodes::kPlannerGoalChannel,
             [] { return std::string("the planner's mode does not take this goal"); });
      return;
    }
    log_.print(stdout, "dmp-planner: t = %.3f s: new goal [%.4f, %.4f, %.4f]%s\n", planner_.clock(),
               position.x(), position.y(), position.z(), orientation ? " with orientation" : "");
  }

  const Options options_;
  nodes::AsyncLog log_;  // the loop never blocks on a slow reader of its output
  Planner planner_;
  const int n_;
  lcm::LCM lcm_;
  nodes::LcmLoop loop_;

  Eigen::VectorXd q_;
  Eigen::VectorXd dq_;
  bool have_status_ = false;
  bool pending_status_ = false;
  std::int64_t status_utime_ = 0;
  double last_status_wall_ = 0.0;
  double last_tick_wall_ = 0.0;
  double start_wall_ = 0.0;

  iiwa_status_t status_{};
  obstacles_t obstacles_{};
  planner_goal_t goal_{};
  iiwa_command_t command_{};
  std::vector<std::uint8_t> command_buffer_;
  planner_state_t state_{};
  std::vector<std::uint8_t> state_buffer_;

  long long commands_sent_ = 0;
  long long overruns_ = 0;
  long long rejected_ = 0;
  long long publish_failures_ = 0;
  long long last_report_second_ = -1;
  double worst_period_error_ = 0.0;
  double worst_compute_ = 0.0;
  PlannerState last_state_ = PlannerState::kWaiting;
};

}  // namespace

int run(const PlannerConfig& config, const Options& options) {
  const nodes::StopSignals signals;
  if (options.realtime_priority > 0 && !nodes::use_realtime_priority(options.realtime_priority)) {
    std::fprintf(stderr,
                 "dmp-planner: SCHED_FIFO priority %d refused, using the default scheduler\n",
                 options.realtime_priority);
  }
  PlannerNode node(config, options, signals);
  node.run();
  return 0;
}

}  // namespace dmpfield::planner_node
