#include "iiwa_sim/sim_node.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/obstacle_config.hpp"

#include "common/async_log.hpp"
#include "common/channels.hpp"
#include "common/drake_iiwa.hpp"
#include "common/lcm_loop.hpp"
#include "common/log_rate.hpp"
#include "common/message_auth.hpp"
#include "common/message_checks.hpp"
#include "common/obstacle_messages.hpp"
#include "common/sender.hpp"
#include "dmpfield/iiwa_command_t.hpp"
#include "dmpfield/iiwa_status_t.hpp"
#include "dmpfield/obstacles_t.hpp"
#include "drake/lcmt_iiwa_command.hpp"
#include "drake/lcmt_iiwa_status.hpp"
#include "iiwa_sim/arm_model.hpp"
#include "iiwa_sim/arm_simulator.hpp"
#include "iiwa_sim/drake_driver.hpp"

namespace dmpfield::sim {
namespace {

constexpr double kMaxLag = 0.1;  // s behind schedule before realtime mode restarts its schedule

std::int32_t saturate32(std::int64_t value) {
  return value > INT32_MAX ? INT32_MAX : static_cast<std::int32_t>(value);
}

ArmModel load_model(const nodes::SimConfig& config) {
  try {
    return load_arm_model(config.urdf, config.base_link, config.tip_link);
  } catch (const std::exception& e) {
    throw ConfigError(config.source + ": urdf = " + config.urdf +
                      ": expected a robot model the simulator can use (" + e.what() + ")");
  }
}

std::unique_ptr<ArmSimulator> make_simulator(const nodes::SimConfig& config,
                                             const ArmModel& model) {
  SimParameters parameters;
  parameters.dt = 1.0 / config.physics_rate;
  parameters.initial_q =
      Eigen::Map<const Eigen::VectorXd>(config.initial_q.data(), config.initial_q.size());
  parameters.watchdog_timeout = config.watchdog_timeout;
  parameters.collision_response = config.collision_response;
  parameters.contact_friction = config.contact_friction;
  parameters.contact_stiffness = config.contact_stiffness;
  parameters.contact_damping = config.contact_damping;
  parameters.stepper = config.stepper;
  try {
    return std::make_unique<ArmSimulator>(model, parameters);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(config.source + ": " + e.what());
  }
}

// Physics steps between status messages: status_every_n_steps, or one Drake status period.
int status_every(const nodes::SimConfig& config, const SimNodeOptions& options) {
  if (options.protocol != RobotProtocol::kDrake) return config.status_every_n_steps;
  const double steps = nodes::kDrakeStatusPeriod * config.physics_rate;
  if (std::fabs(steps - std::round(steps)) > 1e-9 || steps < 1.0) {
    throw ConfigError(config.source + ": physics_rate = " + std::to_string(config.physics_rate) +
                      ": expected a multiple of 200 Hz with --protocol drake (a status every " +
                      "5 ms)");
  }
  return static_cast<int>(std::lround(steps));
}

std::unique_ptr<DrakeDriver> make_drake_driver(const SimNodeOptions& options, const ArmModel& model,
                                               const ArmSimulator& sim) {
  if (options.protocol != RobotProtocol::kDrake) return nullptr;
  return std::make_unique<DrakeDriver>(model.chain.lower_limits(), model.chain.upper_limits(),
                                       sim.state().q, sim.dt(), nodes::kDrakeStatusPeriod);
}

class SimNode {
 public:
  SimNode(const nodes::SimConfig& config, const SimNodeOptions& options,
          const nodes::StopSignals& signals)
      : config_(config),
        options_(options),
        model_(load_model(config)),
        sim_(make_simulator(config, model_)),
        lcm_(options.lcm_url),
        loop_(lcm_, signals),
        status_every_(status_every(config, options)),
        drake_(make_drake_driver(options, model_, *sim_)),
        command_auth_(options.key, false),
        obstacles_auth_(options.key, true) {
    if (options.key && drake_) throw std::invalid_argument(nodes::kDrakeKeyRefusal);
    const int n = sim_->num_joints();
    status_.num_joints = n;
    status_.joint_position_measured.resize(n);
    status_.joint_velocity_estimated.resize(n);
    status_.joint_velocity_commanded.resize(n);
    status_.joint_torque_measured.resize(n);
    status_buffer_.resize(status_.getEncodedSize() + ArmSimulator::kMaxFaultLength);  // + fault
    command_.joint_velocity.reserve(n);
    obstacles_.obstacles.reserve(ObstacleSet::kCapacity);
    if (drake_) {
      subscribe_drake(n);
    } else {
      lcm_.subscribe(options.command_channel, &SimNode::on_command, this);
    }
    lcm_.subscribe(nodes::kObstaclesChannel, &SimNode::on_obstacles, this);
  }

  // Log lines dropped so far because the output was not read fast enough.
  long long log_lines_dropped() const { return log_.dropped(); }

  void run() {
    log_.print(stdout,
               "iiwa-sim: %s, %d joints from %s, %g Hz physics, %s mode, %s protocol (status on "
               "%s every %d steps, commands on %s)\n",
               config_.source.c_str(), sim_->num_joints(), config_.urdf.c_str(),
               config_.physics_rate, options_.lockstep ? "lockstep" : "realtime",
               to_string(options_.protocol), status_channel_.c_str(), status_every_,
               options_.command_channel.c_str());
    for (const Obstacle& obstacle : options_.obstacles) sim_->add_permanent_obstacle(obstacle);
    if (!options_.obstacles.empty()) {
      log_.print(stdout, "iiwa-sim: %zu configured obstacle(s)\n", options_.obstacles.size());
    }
    start_wall_ = nodes::monotonic_seconds();
    if (options_.lockstep) {
      run_lockstep();
    } else {
      run_realtime();
    }
    log_.print(stdout,
               "iiwa-sim: stopped at t = %.3f s after %lld steps (%lld statuses dropped), commands "
               "rejected %lld\n",
               sim_->state().sim_time, static_cast<long long>(sim_->state().steps),
               statuses_dropped_, commands_rejected_);
  }

 private:
  // The clock of the watchdog and of obstacle lifetimes (s).
  double now() const {
    return options_.lockstep ? sim_->state().sim_time : nodes::monotonic_seconds() - start_wall_;
  }

  void run_realtime() {
    publish_status();
    double deadline = start_wall_ + sim_->dt();
    while (!nodes::StopSignals::requested()) {
      loop_.handle_until(deadline);
      if (nodes::StopSignals::requested()) break;
      step();
      if (sim_->state().steps % status_every_ == 0) publish_status();
      deadline += sim_->dt();
      const double wall = nodes::monotonic_seconds();
      if (wall - deadline > kMaxLag) {
        if (nodes::should_log(++lag_restarts_)) {
          log_.print(stderr,
                     "iiwa-sim: %.3f s behind real time at t = %.3f s, restarting the "
                     "schedule (%lld times)\n",
                     wall - deadline, sim_->state().sim_time, lag_restarts_);
        }
        deadline = wall;
      }
    }
  }

  void run_lockstep() {
    while (!nodes::StopSignals::requested()) {
      if (sim_->state().steps % status_every_ == 0) {
        answered_ = !publish_status();  // a dropped status gets no answer
        awaited_utime_ = status_.utime;
        loop_.handle_until(nodes::monotonic_seconds() + config_.lockstep_timeout,
                           [this] { return answered_; });
        if (nodes::StopSignals::requested()) break;
        if (!answered_ && nodes::should_log(++lockstep_timeouts_)) {
          log_.print(stderr,
                     "iiwa-sim: lockstep: no command for status utime %lld within %g s, "
                     "stepping without one (%lld times)\n",
                     static_cast<long long>(awaited_utime_), config_.lockstep_timeout,
                     lockstep_timeouts_);
        }
      }
      step();
    }
  }

  void step() {
    if (drake_) drive_drake();
    const StepEvents events = sim_->step(now());
    const SimState& state = sim_->state();
    if (events.watchdog_engaged) {
      log_.print(stderr,
                 "iiwa-sim: watchdog: no valid command for %g s at t = %.3f s, holding the "
                 "arm\n",
                 config_.watchdog_timeout, state.sim_time);
    }
    if (events.fault) log_.print(stderr, "iiwa-sim: physics fault: %s\n", state.fault);
    if (events.obstacles_expired > 0) {
      log_.print(stderr, "iiwa-sim: %d obstacle(s) expired at t = %.3f s\n",
                 events.obstacles_expired, state.sim_time);
    }
    const auto second = static_cast<long long>(std::floor(state.sim_time + 1e-9));
    if (second > last_progress_second_) {
      last_progress_second_ = second;
      log_.print(
          stdout,
          "iiwa-sim: t = %.3f s, %lld steps, contacts %d (total %lld), commands rejected %lld, "
          "obstacles %d (rejected %lld), watchdog %s, log lines dropped %lld\n",
          state.sim_time, static_cast<long long>(state.steps), state.num_contacts,
          static_cast<long long>(state.contacts_total), commands_rejected_, state.num_obstacles,
          obstacles_rejected_, state.watchdog_engaged ? "engaged" : "off", log_.dropped());
    }
  }

  // --drop-status: true when this status is to be dropped (counted).
  bool drop_this_status() {
    if (options_.drop_status > 0.0 && uniform_(random_) < options_.drop_status) {
      ++statuses_dropped_;
      return true;
    }
    return false;
  }

  // Publishes the status; false when --drop-status dropped it.
  bool publish_status() {
    if (drake_) return publish_drake_status();
    const SimState& state = sim_->state();
    status_.utime = std::llround(state.sim_time * 1e6);
    for (int j = 0; j < sim_->num_joints(); ++j) {
      status_.joint_position_measured[j] = state.q(j);
      status_.joint_velocity_estimated[j] = state.qd(j);
      status_.joint_velocity_commanded[j] = state.qd_target(j);
      status_.joint_torque_measured[j] = state.tau(j);
    }
    status_.command_utime = state.command_utime;
    status_.watchdog_engaged = state.watchdog_engaged;
    status_.joints_at_limit = state.joints_at_limit;
    status_.num_contacts = state.num_contacts;
    status_.contacts_total = saturate32(state.contacts_total);
    status_.commands_rejected = saturate32(commands_rejected_);
    status_.num_obstacles = state.num_obstacles;
    status_.obstacles_rejected = saturate32(obstacles_rejected_);
    status_.sim_time = state.sim_time;
    status_.flange_clearance = std::isfinite(state.tip_clearance) ? state.tip_clearance : 1e9;
    status_.arm_clearance = std::isfinite(state.arm_clearance) ? state.arm_clearance : 1e9;
    status_.contact_links = state.contact_links;
    if (status_.fault != state.fault) status_.fault = state.fault;  // allocates only on a fault
    if (drop_this_status()) return false;
    stamp_.stamp(status_);
    const int size = nodes::encode_signed(
        status_, status_buffer_.data(), static_cast<int>(status_buffer_.size()),
        status_channel_.c_str(), options_.key.get(), options_.key ? nodes::unix_utime_now() : 0);
    if (size < 0 || lcm_.publish(status_channel_, status_buffer_.data(), size) != 0) {
      if (nodes::should_log(++publish_failures_)) {
        log_.print(stderr, "iiwa-sim: publishing %s failed (%lld times)\n", status_channel_.c_str(),
                   publish_failures_);
      }
    }
    return true;
  }

  // reason() gives the log text; it is only called (and allocates) when the line is logged.
  template <class Reason>
  void reject_command(Reason reason) {
    if (nodes::should_log(++commands_rejected_)) {
      log_.print(stderr, "iiwa-sim: rejected %s: %s (%lld rejected so far)\n",
                 options_.command_channel.c_str(), reason().c_str(), commands_rejected_);
    }
  }

  // A valid command from a sender that is not the commander, replayed, or without a sender id:
  // counted with the invalid ones; the first of each kind and sender is logged, then as
  // should_log allows.
  void reject_source(nodes::SourceVerdict verdict) {
    ++commands_rejected_;
    if (source_log_.count(static_cast<int>(verdict), command_.sender_id)) {
      log_.print(stderr, "iiwa-sim: rejected %s: %s (%lld of this kind, %lld rejected so far)\n",
                 options_.command_channel.c_str(),
                 nodes::describe(verdict, command_.sender_id, command_.sequence, commander_.id(),
                                 commander_.last_sequence())
                     .c_str(),
                 source_log_.total(static_cast<int>(verdict)), commands_rejected_);
    }
  }

  // A message that failed authentication or its sender's sequence, counted in `count`.
  void reject_auth(const char* channel, const nodes::AuthCheck& check, long long& count) {
    ++count;
    if (check.log) {
      log_.print(stderr, "iiwa-sim: rejected %s: %s (%lld rejected so far)\n", channel,
                 nodes::describe(check).c_str(), count);
    }
  }

  template <class Reason>
  void reject_obstacle(Reason reason) {
    if (nodes::should_log(++obstacles_rejected_)) {
      log_.print(stderr, "iiwa-sim: rejected %s entry: %s (%lld rejected so far)\n",
                 nodes::kObstaclesChannel, reason().c_str(), obstacles_rejected_);
    }
  }

  void on_command(const lcm::ReceiveBuffer* buffer, const std::string&) {
    const char* channel = options_.command_channel.c_str();
    const std::int64_t receipt = nodes::unix_utime_now();
    const nodes::AuthCheck auth = command_auth_.authenticate(
        channel, buffer->data, static_cast<int>(buffer->data_size), receipt);
    if (!auth.ok()) {
      reject_auth(channel, auth, commands_rejected_);
      return;
    }
    const nodes::MessageCheck check = nodes::receive_iiwa_command(
        buffer->data, static_cast<int>(buffer->data_size), sim_->num_joints(), command_);
    if (!check.ok()) {
      reject_command([&] {
        return nodes::describe_received(check, buffer->data, static_cast<int>(buffer->data_size));
      });
      return;
    }
    const nodes::AuthCheck sequence =
        command_auth_.accept_sequence(command_.sender_id, command_.sequence, receipt);
    if (!sequence.ok()) {
      reject_auth(channel, sequence, commands_rejected_);
      return;
    }
    const nodes::SourceVerdict source =
        commander_.accept(command_.sender_id, command_.sequence, now());
    if (source != nodes::SourceVerdict::kAccepted) {
      reject_source(source);
      return;
    }
    if (options_.lockstep && command_.status_utime != awaited_utime_) {
      if (nodes::should_log(++stale_commands_)) {
        log_.print(stderr,
                   "iiwa-sim: lockstep: ignored a command for status utime %lld while "
                   "waiting for %lld (%lld ignored so far)\n",
                   static_cast<long long>(command_.status_utime),
                   static_cast<long long>(awaited_utime_), stale_commands_);
      }
      return;
    }
    const CommandOutcome outcome =
        sim_->command_velocities(command_.joint_velocity.data(), command_.status_utime, now());
    answered_ = true;
    if (outcome.clamped_joints > 0 && nodes::should_log(++commands_clamped_)) {
      log_.print(stderr,
                 "iiwa-sim: clamped %d joint velocities of a command to their limits (%lld "
                 "commands clamped so far)\n",
                 outcome.clamped_joints, commands_clamped_);
    }
    if (outcome.resumed) {
      log_.print(stderr, "iiwa-sim: watchdog: commands resumed at t = %.3f s\n",
                 sim_->state().sim_time);
    }
  }

  // Drake's iiwa protocol (drake_driver.hpp).
  void subscribe_drake(int n) {
    drake_status_.num_joints = n;
    for (std::vector<double>* array :
         {&drake_status_.joint_position_measured, &drake_status_.joint_velocity_estimated,
          &drake_status_.joint_position_commanded, &drake_status_.joint_position_ipo,
          &drake_status_.joint_torque_measured, &drake_status_.joint_torque_commanded,
          &drake_status_.joint_torque_external}) {
      array->resize(n);
    }
    drake_status_buffer_.resize(drake_status_.getEncodedSize());
    drake_command_.joint_position.reserve(n);
    drake_command_.joint_torque.reserve(n);
    lcm_.subscribe(options_.command_channel, &SimNode::on_drake_command, this);
  }

  void drive_drake() {
    const Eigen::VectorXd& v = drake_->velocity_targets(sim_->state().q);
    sim_->command_velocities(v.data(), drake_command_utime_, now());
  }

  bool publish_drake_status() {
    const SimState& state = sim_->state();
    drake_status_.utime = std::llround(state.sim_time * 1e6);
    status_.utime = drake_status_.utime;  // the lockstep loop awaits the answer to this utime
    drake_->fill_status(state, drake_status_);
    if (drop_this_status()) return false;
    const int size =
        drake_status_.encode(drake_status_buffer_.data(), 0, drake_status_buffer_.size());
    if (size < 0 || lcm_.publish(status_channel_, drake_status_buffer_.data(), size) != 0) {
      if (nodes::should_log(++publish_failures_)) {
        log_.print(stderr, "iiwa-sim: publishing %s failed (%lld times)\n", status_channel_.c_str(),
                   publish_failures_);
      }
    }
    return true;
  }

  void on_drake_command(const lcm::ReceiveBuffer* buffer, const std::string&) {
    const nodes::MessageCheck check = nodes::receive_drake_iiwa_command(
        buffer->data, static_cast<int>(buffer->data_size), sim_->num_joints(), drake_command_);
    if (!check.ok()) {
      reject_command([&] {
        return nodes::describe_received(check, buffer->data, static_cast<int>(buffer->data_size));
      });
      return;
    }
    if (options_.lockstep && drake_command_.utime != awaited_utime_) {
      if (nodes::should_log(++stale_commands_)) {
        log_.print(stderr,
                   "iiwa-sim: lockstep: ignored a command of utime %lld while waiting for %lld "
                   "(%lld ignored so far)\n",
                   static_cast<long long>(drake_command_.utime),
                   static_cast<long long>(awaited_utime_), stale_commands_);
      }
      return;
    }
    const int clamped = drake_->accept(drake_command_.joint_position.data());
    drake_command_utime_ = drake_command_.utime;
    answered_ = true;
    if (clamped > 0 && nodes::should_log(++commands_clamped_)) {
      log_.print(stderr,
                 "iiwa-sim: clamped %d joint positions of a command to the joint limits minus "
                 "1 degree (%lld commands clamped so far)\n",
                 clamped, commands_clamped_);
    }
  }

  // The simulator's obstacles as the table apply_obstacles updates (geometry only: the field
  // gains do not matter here).
  struct ObstacleTable {
    ArmSimulator& sim;
    ObstacleUpdate update(int id, const Obstacle& obstacle, double lifetime, double now) {
      return sim.add_or_update_obstacle(id, obstacle, lifetime, now);
    }
    void remove(int id) { sim.remove_obstacle(id); }
    std::string refusal(ObstacleUpdate update) const { return sim.refusal(update); }
  };

  void on_obstacles(const lcm::ReceiveBuffer* buffer, const std::string&) {
    const std::int64_t receipt = nodes::unix_utime_now();
    const nodes::AuthCheck auth = obstacles_auth_.authenticate(
        nodes::kObstaclesChannel, buffer->data, static_cast<int>(buffer->data_size), receipt);
    if (!auth.ok()) {
      reject_auth(nodes::kObstaclesChannel, auth, obstacles_rejected_);
      return;
    }
    const nodes::MessageCheck framing =
        nodes::receive_obstacles(buffer->data, static_cast<int>(buffer->data_size), obstacles_);
    if (!framing.ok()) {
      reject_obstacle([&framing] { return nodes::describe(framing); });
      return;
    }
    const nodes::AuthCheck sequence =
        obstacles_auth_.accept_sequence(obstacles_.sender_id, obstacles_.sequence, receipt);
    if (!sequence.ok()) {
      reject_auth(nodes::kObstaclesChannel, sequence, obstacles_rejected_);
      return;
    }
    ObstacleTable table{*sim_};
    nodes::apply_obstacles(obstacles_, receipt, now(), Obstacle{}, nodes::ObstacleBounds{}, table,
                           owners_, [this](auto reason) { reject_obstacle(reason); });
  }

  // Every line logged while the node runs goes through log_: the step loop never blocks on a slow
  // reader of its output (lines that do not fit are dropped and counted).
  nodes::AsyncLog log_;
  const nodes::SimConfig& config_;
  const SimNodeOptions options_;
  const ArmModel model_;
  const std::unique_ptr<ArmSimulator> sim_;
  lcm::LCM lcm_;
  nodes::LcmLoop loop_;
  const std::string status_channel_ = options_.status_channel;
  const int status_every_;
  const std::unique_ptr<DrakeDriver> drake_;  // null with the dmpfield protocol

  iiwa_status_t status_{};
  nodes::SenderStamp stamp_;
  // The planner followed: released when no valid command came for the watchdog timeout.
  nodes::SourceLock commander_{config_.watchdog_timeout};
  nodes::RejectionLog source_log_;
  std::vector<std::uint8_t> status_buffer_;
  iiwa_command_t command_{};
  obstacles_t obstacles_{};
  nodes::ObstacleOwners owners_;  // which sender added each live obstacle id
  ::drake::lcmt_iiwa_status drake_status_{};
  std::vector<std::uint8_t> drake_status_buffer_;
  ::drake::lcmt_iiwa_command drake_command_{};
  std::int64_t drake_command_utime_ = 0;
  nodes::MessageVerifier command_auth_;    // IIWA_COMMAND
  nodes::MessageVerifier obstacles_auth_;  // OBSTACLES

  double start_wall_ = 0.0;
  std::int64_t awaited_utime_ = 0;
  bool answered_ = false;
  long long last_progress_second_ = 0;
  long long commands_rejected_ = 0;
  long long commands_clamped_ = 0;
  long long stale_commands_ = 0;
  long long obstacles_rejected_ = 0;
  long long lockstep_timeouts_ = 0;
  long long lag_restarts_ = 0;
  long long publish_failures_ = 0;
  long long statuses_dropped_ = 0;
  std::mt19937_64 random_{20261215};  // --drop-status draws: a fixed seed
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

}  // namespace

std::vector<Obstacle> load_configured_obstacles(const std::string& path) {
  return parse_obstacles(ConfigNode::load(path)["obstacles"], 3);
}

int run_sim_node(const nodes::SimConfig& config, const SimNodeOptions& options) {
  const nodes::StopSignals signals;
  if (options.realtime_priority > 0 && !nodes::use_realtime_priority(options.realtime_priority)) {
    std::fprintf(stderr, "iiwa-sim: SCHED_FIFO priority %d refused, using the default scheduler\n",
                 options.realtime_priority);
  }
  long long dropped = 0;
  {
    SimNode node(config, options, signals);
    node.run();
    dropped = node.log_lines_dropped();
  }  // the log writes what it holds before the node is gone
  if (dropped > 0) {
    std::fprintf(stderr, "iiwa-sim: %lld log lines dropped (the output was not read fast enough)\n",
                 dropped);
  }
  return 0;
}

}  // namespace dmpfield::sim
