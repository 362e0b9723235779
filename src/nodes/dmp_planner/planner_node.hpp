// dmp-planner's LCM process: the Planner's control tick at a fixed rate, fed by IIWA_STATUS,
// OBSTACLES and PLANNER_GOAL, publishing IIWA_COMMAND and PLANNER_STATE every tick.
//
// Realtime mode: ticks on absolute CLOCK_MONOTONIC deadlines (1 / planner.rate apart), each
// answering the latest IIWA_STATUS; between ticks LCM is handled by polling its file descriptor
// up to the next deadline. A tick that starts late counts as an overrun and the schedule
// continues from now: missed ticks are never caught up in a burst.
// Lockstep mode: one tick per IIWA_STATUS, answering it (deterministic with iiwa-sim
// --lockstep).
// Before the first status the planner waits and sends no command. On SIGINT or SIGTERM it sends
// a zero-velocity command and returns.
#pragma once

#include <string>

#include "dmpfield/planner/planner_config.hpp"

namespace dmpfield::planner_node {

struct Options {
  std::string config_path;
  std::string lcm_url;  // empty: LCM's default
  bool lockstep = false;
  int realtime_priority = 0;  // SCHED_FIFO priority, 0: the default scheduler
};

// Runs until a stop signal; returns the exit code (0). Throws std::runtime_error when LCM fails,
// std::invalid_argument when the configuration does not fit the robot.
int run(const PlannerConfig& config, const Options& options);

}  // namespace dmpfield::planner_node
