// SPDX-License-Identifier: BSD-3-Clause
// The node behind run_sim_node (sim_node.hpp): ArmSimulator, the LCM handlers and the loops, as one
// class over two files: sim_node.cpp (construction, the realtime and lockstep loops, the step)
// and sim_messages.cpp (the status it publishes, the commands and obstacles it receives).
// Private to iiwa-sim.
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
#include "dmpfield/iiwa_command_t.hpp"
#include "dmpfield/iiwa_status_t.hpp"
#include "dmpfield/obstacles_t.hpp"
#include "drake/lcmt_iiwa_command.hpp"
#include "drake/lcmt_iiwa_status.hpp"
#include "iiwa_sim/drake_driver.hpp"
#include "iiwa_sim/sim_config.hpp"
#include "iiwa_sim/sim_node.hpp"
#include "iiwa_sim/sim_rejections.hpp"
#include "sim/arm_model.hpp"
#include "sim/arm_simulator.hpp"

namespace dmpfield::sim {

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
  double now() const {
    return options_.lockstep ? sim_->state().sim_time : nodes::monotonic_seconds() - start_wall_;
  }

  // sim_node.cpp: the loops and one physics step with its log lines.
  void run_realtime();
  void run_lockstep();
  void step();

  // sim_messages.cpp.
  // --drop-status: true when this status is to be dropped (counted).
  bool drop_this_status();
  // Publishes the status; false when --drop-status dropped it.
  bool publish_status();
  void on_command(const lcm::ReceiveBuffer* buffer, const std::string& channel);
  // Drake's iiwa protocol (drake_driver.hpp).
  void subscribe_drake(int n);
  void drive_drake();
  bool publish_drake_status();
  void on_drake_command(const lcm::ReceiveBuffer* buffer, const std::string& channel);
  void on_obstacles(const lcm::ReceiveBuffer* buffer, const std::string& channel);

  // Every line logged while the node runs goes through log_: the step loop never blocks on a slow
  // reader of its output (lines that do not fit are dropped and counted).
  nodes::AsyncLog log_;
  const SimConfig& config_;
  const SimNodeOptions options_;
  const ArmModel model_;
  const std::unique_ptr<ArmSimulator> sim_;
  lcm::LCM lcm_;
  nodes::LcmLoop loop_;
  const std::string status_channel_ = options_.status_channel;
  const int status_every_;
  const std::unique_ptr<DrakeDriver> drake_;  // null with the dmpfield protocol

  iiwa_status_t status_{};
  nodes::Publisher bus_{lcm_, log_, "iiwa-sim", options_.key};
  // The planner followed: released when no valid command came for the watchdog timeout.
  nodes::SourceLock commander_{config_.physics.watchdog_timeout};
  // Refusals (sim_rejections.hpp), counted in IIWA_STATUS.commands_rejected and
  // obstacles_rejected.
  nodes::RefusalCount commands_rejected_;
  nodes::RefusalCount obstacles_rejected_;
  nodes::Rejections rejections_{log_, "iiwa-sim", kSimRejectionNames, kSimRejectionKinds,
                                kAuthFirst};
  nodes::Receiver<iiwa_command_t> command_in_;
  nodes::Receiver<::drake::lcmt_iiwa_command> drake_command_in_;
  nodes::Receiver<obstacles_t> obstacles_in_;
  const nodes::ObstacleBounds bounds_ = config_.obstacle_bounds;  // what an obstacle must lie in
  std::vector<std::uint8_t> status_buffer_;
  nodes::ObstacleOwners owners_;  // which sender added each live obstacle id
  ::drake::lcmt_iiwa_status drake_status_{};
  std::vector<std::uint8_t> drake_status_buffer_;
  std::int64_t drake_command_utime_ = 0;

  double start_wall_ = 0.0;
  std::int64_t awaited_utime_ = 0;
  bool answered_ = false;
  long long last_progress_second_ = 0;
  long long commands_clamped_ = 0;
  long long stale_commands_ = 0;
  long long lockstep_timeouts_ = 0;
  long long lag_restarts_ = 0;
  long long statuses_dropped_ = 0;
  std::mt19937_64 random_{20261215};  // --drop-status draws: a fixed seed
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

}  // namespace dmpfield::sim
