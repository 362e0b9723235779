// SPDX-License-Identifier: BSD-3-Clause
// run_sim_node (sim_node.hpp) and SimNode (sim_node_impl.hpp): construction, the realtime and
// lockstep loops, the physics step and its log lines.
#include "iiwa_sim/sim_node.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/drake_iiwa.hpp"
#include "common/lcm_loop.hpp"
#include "common/log_rate.hpp"
#include "dmpfield/config/bounds_config.hpp"
#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/obstacle_config.hpp"
#include "iiwa_sim/sim_node_impl.hpp"

namespace dmpfield::sim {
namespace {

constexpr double kMaxLag = 0.1;  // s behind schedule before realtime mode restarts its schedule

ArmModel load_model(const SimConfig& config) {
  try {
    return load_arm_model(config.urdf, config.base_link, config.tip_link);
  } catch (const std::exception& e) {
    throw ConfigError(config.source + ": urdf = " + config.urdf +
                      ": expected a robot model the simulator can use (" + e.what() + ")");
  }
}

std::unique_ptr<ArmSimulator> make_simulator(const SimConfig& config, const ArmModel& model) {
  try {
    return std::make_unique<ArmSimulator>(model, config.physics);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(config.source + ": " + e.what());
  }
}

// Physics steps between status messages: status_every_n_steps, or one Drake status period.
int status_every(const SimConfig& config, const SimNodeOptions& options) {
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

}  // namespace

SimNode::SimNode(const SimConfig& config, const SimNodeOptions& options,
                 const nodes::StopSignals& signals)
    : config_(config),
      options_(options),
      model_(load_model(config)),
      sim_(make_simulator(config, model_)),
      lcm_(options.lcm_url),
      loop_(lcm_, signals),
      status_every_(status_every(config, options)),
      drake_(make_drake_driver(options, model_, *sim_)),
      command_in_(rejections_, options.command_channel, commands_rejected_, kCommandInvalid,
                  options.key, false, sim_->num_joints()),
      drake_command_in_(rejections_, options.command_channel, commands_rejected_, kCommandInvalid,
                        nullptr, false, sim_->num_joints()),
      obstacles_in_(rejections_, nodes::kObstaclesChannel, obstacles_rejected_,
                    obstacle_kind(nodes::ObstacleRefusal::kInvalid), options.key, true) {
  if (options.key && drake_) throw std::invalid_argument(nodes::kDrakeKeyRefusal);
  const int n = sim_->num_joints();
  status_.num_joints = n;
  status_.joint_position_measured.resize(n);
  status_.joint_velocity_estimated.resize(n);
  status_.joint_velocity_commanded.resize(n);
  status_.joint_torque_measured.resize(n);
  status_buffer_.resize(status_.getEncodedSize() + ArmSimulator::kMaxFaultLength);  // + fault
  command_in_.message().joint_velocity.reserve(n);
  obstacles_in_.message().obstacles.reserve(ObstacleSet::kCapacity);
  if (drake_) {
    subscribe_drake(n);
  } else {
    lcm_.subscribe(options.command_channel, &SimNode::on_command, this);
  }
  lcm_.subscribe(nodes::kObstaclesChannel, &SimNode::on_obstacles, this);
}

void SimNode::run() {
  log_.print(stdout,
             "iiwa-sim: %s, %d joints from %s, %g Hz physics, %s mode, %s protocol (status on "
             "%s every %d steps, commands on %s)\n",
             config_.source.c_str(), sim_->num_joints(), config_.urdf.c_str(), config_.physics_rate,
             options_.lockstep ? "lockstep" : "realtime", to_string(options_.protocol),
             status_channel_.c_str(), status_every_, options_.command_channel.c_str());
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
  // In lockstep, what it promises (one command per status), counted where it is kept: the tests
  // read these counts rather than count datagrams they may not all receive.
  char lockstep[96] = "";
  if (options_.lockstep) {
    std::snprintf(lockstep, sizeof(lockstep),
                  "; lockstep: %lld statuses unanswered, %lld commands ignored", lockstep_timeouts_,
                  stale_commands_);
  }
  log_.print(stdout,
             "iiwa-sim: stopped at t = %.3f s after %lld steps (%lld statuses dropped), commands "
             "rejected %lld%s\n",
             sim_->state().sim_time, static_cast<long long>(sim_->state().steps), statuses_dropped_,
             commands_rejected_.value, lockstep);
}

void SimNode::run_realtime() {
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

void SimNode::run_lockstep() {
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

void SimNode::step() {
  if (drake_) drive_drake();
  const StepEvents events = sim_->step(now());
  const SimState& state = sim_->state();
  if (events.watchdog_engaged) {
    log_.print(stderr,
               "iiwa-sim: watchdog: no valid command for %g s at t = %.3f s, holding the "
               "arm\n",
               config_.physics.watchdog_timeout, state.sim_time);
  }
  if (events.fault) log_.print(stderr, "iiwa-sim: physics fault: %s\n", state.fault);
  if (events.obstacles_expired > 0) {
    log_.print(stderr, "iiwa-sim: %d obstacle(s) expired at t = %.3f s\n", events.obstacles_expired,
               state.sim_time);
  }
  const auto second = static_cast<long long>(std::floor(state.sim_time + 1e-9));
  if (second > last_progress_second_) {
    last_progress_second_ = second;
    log_.print(
        stdout,
        "iiwa-sim: t = %.3f s, %lld steps, contacts %d (total %lld), commands rejected %lld, "
        "obstacles %d (rejected %lld), watchdog %s, log lines dropped %lld\n",
        state.sim_time, static_cast<long long>(state.steps), state.num_contacts,
        static_cast<long long>(state.contacts_total), commands_rejected_.value, state.num_obstacles,
        obstacles_rejected_.value, state.watchdog_engaged ? "engaged" : "off", log_.dropped());
    if (rejections_.kinds().summary_due(now())) {
      char counts[512];
      log_.print(stderr, "iiwa-sim: t = %.3f s: rejected so far: %s\n", state.sim_time,
                 rejections_.kinds().summary(counts, sizeof(counts)));
    }
  }
}

std::vector<Obstacle> load_configured_obstacles(const std::string& path,
                                                const ObstacleBounds& bounds) {
  const ConfigNode list = ConfigNode::load(path)["obstacles"];
  std::vector<Obstacle> obstacles = parse_obstacles(list, 3);
  check_configured_obstacles(list, obstacles, bounds, "obstacle_bounds");
  return obstacles;
}

int run_sim_node(const SimConfig& config, const SimNodeOptions& options) {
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
