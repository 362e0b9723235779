// SPDX-License-Identifier: BSD-3-Clause
// The node behind run_sim_node (sim_node.hpp). SimNode only wires: the bus (common/receiver.hpp
// in, common/publisher.hpp out), the protocol's link (sim_link.hpp: commands in, status out,
// chosen at construction), the obstacles' gate and the simulator (src/sim/), with the loops:
// sim_node.cpp (construction, the realtime and lockstep loops, the step) and sim_messages.cpp
// (the status it publishes, the obstacles it receives, the small classes below). Private to
// iiwa-sim.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/async_log.hpp"
#include "common/lcm_loop.hpp"
#include "common/log_rate.hpp"
#include "common/message_auth.hpp"
#include "common/obstacle_messages.hpp"
#include "common/publisher.hpp"
#include "common/receiver.hpp"
#include "common/sender.hpp"
#include "dmpfield/obstacles_t.hpp"
#include "iiwa_sim/sim_config.hpp"
#include "iiwa_sim/sim_link.hpp"
#include "iiwa_sim/sim_node.hpp"
#include "iiwa_sim/sim_rejections.hpp"
#include "sim/arm_model.hpp"
#include "sim/arm_simulator.hpp"

namespace dmpfield::sim {

// --drop-status: drops a share of the statuses at random (a fixed seed: a lockstep run is
// repeatable), counted.
class StatusDropper {
 public:
  explicit StatusDropper(double share) : share_(share) {}
  bool drop();  // true when this status is to be dropped
  long long dropped() const { return dropped_; }

 private:
  const double share_;
  std::mt19937_64 random_{20261215};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  long long dropped_ = 0;
};

// The realtime loop's clock: wall time since start, the progress line's second, and the
// schedule's restarts when it falls behind.
class RunClock {
 public:
  void start() { start_wall_ = nodes::monotonic_seconds(); }
  double start_wall() const { return start_wall_; }
  double since_start() const { return nodes::monotonic_seconds() - start_wall_; }
  // True once per second of `sim_time` (the progress line).
  bool new_second(double sim_time);
  long long lag_restart() { return ++lag_restarts_; }

 private:
  double start_wall_ = 0.0;
  long long last_second_ = 0;
  long long lag_restarts_ = 0;
};

// OBSTACLES: received, and each entry applied to the simulator's obstacles or rejected.
class SimObstacleGate {
 public:
  SimObstacleGate(nodes::Rejections& rejections, nodes::RefusalCount& count,
                  std::shared_ptr<const nodes::MessageKey> key, const ObstacleBounds& bounds);
  void receive(const void* data, int size, std::int64_t receipt_utime, ArmSimulator& sim,
               double now);

 private:
  nodes::Rejections& rejections_;
  nodes::RefusalCount& count_;
  nodes::Receiver<obstacles_t> in_;
  nodes::ObstacleOwners owners_;        // which sender added each live obstacle id
  const nodes::ObstacleBounds bounds_;  // what an obstacle must lie in
};

class SimNode {
 public:
  // Loads the URDF (once) and builds the simulator; subscribes the command and obstacle channels.
  // Throws ConfigError when the model or the configuration does not fit.
  SimNode(const SimConfig& config, const SimNodeOptions& options,
          const nodes::StopSignals& signals);

  // Log lines dropped so far because the output was not read fast enough.
  long long log_lines_dropped() const { return log_.dropped(); }

  // Runs the realtime or the lockstep loop until a stop signal.
  void run();

 private:
  // The clock of the watchdog and of obstacle lifetimes (s).
  double now() const { return lockstep_.on() ? sim_->state().sim_time : clock_.since_start(); }

  // sim_node.cpp: the loops and one physics step with its log lines.
  void run_realtime();
  void run_lockstep();
  void step();
  // sim_messages.cpp: publishes the status; false when --drop-status dropped it.
  bool publish_status();

  // Every line logged while the node runs goes through log_: the step loop never blocks on a slow
  // reader of its output (lines that do not fit are dropped and counted).
  nodes::AsyncLog log_;
  const SimConfig& config_;
  const SimNodeOptions options_;
  const ArmModel model_;
  const std::unique_ptr<ArmSimulator> sim_;
  lcm::LCM lcm_;
  nodes::LcmLoop loop_;
  nodes::Publisher bus_;
  SimRefusals refusals_;
  nodes::Rejections rejections_;  // sim_rejections.hpp
  const std::unique_ptr<SimArmLink> arm_;
  SimObstacleGate obstacles_;
  StatusDropper dropper_;
  Lockstep lockstep_;
  RunClock clock_;
};

}  // namespace dmpfield::sim
