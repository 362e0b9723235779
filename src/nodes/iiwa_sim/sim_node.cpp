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

}  // namespace

SimNode::SimNode(const SimConfig& config, const SimNodeOptions& options,
                 const nodes::StopSignals& signals)
    : config_(config),
      options_(options),
      model_(load_model(config)),
      sim_(make_simulator(config, model_)),
      lcm_(options.lcm_url),
      loop_(lcm_, signals),
      bus_(lcm_, log_, "iiwa-sim", options.key),
      rejections_(log_, "iiwa-sim", kSimRejectionNames, kSimRejectionKinds, kAuthFirst),
      arm_(make_sim_link(options.protocol, config, model_, *sim_,
                         SimWiring{bus_, log_, rejections_, refusals_, options.status_channel,
                                   options.command_channel})),
      obstacles_(rejections_, refusals_.obstacles, options.key, config.obstacle_bounds),
      dropper_(options.drop_status),
      lockstep_(options.lockstep) {
  using Buffer = const lcm::ReceiveBuffer*;
  lcm_.subscribeFunction(
      options.command_channel,
      +[](Buffer buffer, const std::string&, SimNode* node) {
        node->arm_->receive(buffer->data, static_cast<int>(buffer->data_size),
                            nodes::arrival_utime(buffer), *node->sim_, node->now(),
                            node->lockstep_);
      },
      this);
  lcm_.subscribeFunction(
      nodes::kObstaclesChannel,
      +[](Buffer buffer, const std::string&, SimNode* node) {
        node->obstacles_.receive(buffer->data, static_cast<int>(buffer->data_size),
                                 nodes::arrival_utime(buffer), *node->sim_, node->now());
      },
      this);
}

void SimNode::run() {
  log_.print(stdout,
             "iiwa-sim: %s, %d joints from %s, %g Hz physics, %s mode, %s protocol (status on "
             "%s every %d steps, commands on %s)\n",
             config_.source.c_str(), sim_->num_joints(), config_.urdf.c_str(), config_.physics_rate,
             options_.lockstep ? "lockstep" : "realtime", to_string(arm_->protocol()),
             options_.status_channel.c_str(), arm_->status_every(),
             options_.command_channel.c_str());
  if (!config_.physics.fixtures.empty()) {
    const Shape& first = config_.physics.fixtures.front();
    log_.print(stdout, "iiwa-sim: %zu fixed obstacle(s) of the physics (%s: %s)\n",
               config_.physics.fixtures.size(), config_.table.given ? "the table" : "fixtures[0]",
               to_string(first.kind));
  }
  for (const Obstacle& obstacle : options_.obstacles) sim_->add_permanent_obstacle(obstacle);
  if (!options_.obstacles.empty()) {
    log_.print(stdout, "iiwa-sim: %zu configured obstacle(s)\n", options_.obstacles.size());
  }
  clock_.start();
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
                  "; lockstep: %lld statuses unanswered, %lld commands ignored",
                  lockstep_.timeouts(), lockstep_.ignored());
  }
  log_.print(stdout,
             "iiwa-sim: stopped at t = %.3f s after %lld steps (%lld statuses dropped), commands "
             "rejected %lld%s\n",
             sim_->state().sim_time, static_cast<long long>(sim_->state().steps),
             dropper_.dropped(), refusals_.commands.value, lockstep);
}

void SimNode::run_realtime() {
  publish_status();
  double deadline = clock_.start_wall() + sim_->dt();
  while (!nodes::StopSignals::requested()) {
    loop_.handle_until(deadline);
    if (nodes::StopSignals::requested()) break;
    step();
    if (sim_->state().steps % arm_->status_every() == 0) publish_status();
    deadline += sim_->dt();
    const double wall = nodes::monotonic_seconds();
    if (wall - deadline > kMaxLag) {
      const long long restarts = clock_.lag_restart();
      if (nodes::should_log(restarts)) {
        log_.print(stderr,
                   "iiwa-sim: %.3f s behind real time at t = %.3f s, restarting the "
                   "schedule (%lld times)\n",
                   wall - deadline, sim_->state().sim_time, restarts);
      }
      deadline = wall;
    }
  }
}

void SimNode::run_lockstep() {
  while (!nodes::StopSignals::requested()) {
    if (sim_->state().steps % arm_->status_every() == 0) {
      publish_status();  // a dropped status gets no answer
      loop_.handle_until(nodes::monotonic_seconds() + config_.lockstep_timeout,
                         [this] { return lockstep_.answered(); });
      if (nodes::StopSignals::requested()) break;
      if (!lockstep_.answered() && lockstep_.timed_out()) {
        log_.print(stderr,
                   "iiwa-sim: lockstep: no command for status utime %lld within %g s, "
                   "stepping without one (%lld times)\n",
                   static_cast<long long>(lockstep_.awaited()), config_.lockstep_timeout,
                   lockstep_.timeouts());
      }
    }
    step();
  }
}

void SimNode::step() {
  arm_->before_step(*sim_, now());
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
  if (clock_.new_second(state.sim_time)) {
    log_.print(
        stdout,
        "iiwa-sim: t = %.3f s, %lld steps, contacts %d (total %lld), commands rejected %lld, "
        "obstacles %d (rejected %lld), watchdog %s, log lines dropped %lld\n",
        state.sim_time, static_cast<long long>(state.steps), state.num_contacts,
        static_cast<long long>(state.contacts_total), refusals_.commands.value, state.num_obstacles,
        refusals_.obstacles.value, state.watchdog_engaged ? "engaged" : "off", log_.dropped());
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
