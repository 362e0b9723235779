// SPDX-License-Identifier: BSD-3-Clause
// dmp-replay: the planner node re-run on a recorded LCM log, and a configuration's demonstrated
// flange path.
//
// Replay: a fresh PlannerNode (the same handlers and tick as dmp-planner, publishing on LCM's
// in-process memq:// provider: no network) is fed the log's IIWA_STATUS, OBSTACLES and
// PLANNER_GOAL messages in log order, with the logger's receipt times; it ticks once per status,
// as dmp-planner --lockstep does, and each command it computes is compared with the recorded
// IIWA_COMMAND that answered the same status (its status_utime).
//
// What can be replayed exactly: a --lockstep run, whose planner ticked once per status. A
// realtime run's planner ticked on its own clock (1 kHz deadlines), answering some statuses twice
// and others never, and received obstacles between ticks at times the log does not hold: its
// ticks cannot be reproduced from the log, and the summary says so. lcm-logger can lose messages
// (UDP): when a status that the planner answered (a recorded command or state names it) is
// missing, the replay stops there, since every later tick depends on it, and says so.
#pragma once

#include <climits>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "dmpfield/config/planner_config.hpp"

namespace dmpfield::replay {

inline constexpr double kCheckTolerance = 1e-9;  // rad/s

struct Difference {
  long long index = -1;           // 1-based among the compared commands, -1: none
  std::int64_t status_utime = 0;  // us
  int joint = -1;                 // 0-based
  double recorded = 0.0;          // rad/s
  double replayed = 0.0;          // rad/s
};

struct ReplayResult {
  long long statuses = 0;                     // IIWA_STATUS messages in the log
  long long recorded_commands = 0;            // IIWA_COMMAND messages in the log
  long long compared = 0;                     // replayed commands with a recorded answer to compare
  long long unanswered = 0;                   // logged statuses without a recorded command
  long long lost_statuses = 0;                // statuses the planner answered that the log lacks
  std::int64_t first_loss_utime = INT64_MAX;  // us, the first of them; replay stops before it
  long long repeated = 0;                     // statuses answered by more than one recorded command
  double max_difference = 0.0;                // rad/s, largest |replayed - recorded| over joints
  Difference largest;
  Difference first;         // the first compared command differing by more than kCheckTolerance
  std::string final_state;  // the replayed planner's state at the end
  // Non-empty when the log's PLANNER_OBSTACLES show other configured obstacles than the
  // configuration's: what differs.
  std::string config_mismatch;
  bool realtime_log() const { return repeated > 1; }  // one repeat: the stop command
  bool complete() const { return lost_statuses == 0; }
  bool exact() const {
    return compared > 0 && first.index < 0 && !realtime_log() && complete() &&
           config_mismatch.empty();
  }
};

// Replays `log_path` (see the file comment). Throws std::runtime_error when the log cannot be
// read or holds no IIWA_STATUS; std::invalid_argument when the configuration does not fit the
// robot.
ReplayResult replay_log(const PlannerConfig& config, const std::string& log_path);

// The summary lines: counts, the largest difference, the first differing command, and why a
// realtime log or a lossy one cannot replay exactly.
void print_summary(const ReplayResult& result, std::ostream& out);

// "t,x,y,z,qw,qx,qy,qz" lines (a header first) of the control point along the configuration's
// demonstration, in the world frame: the demonstration itself in pose and position mode (identity
// orientation without one), its forward kinematics in joint mode. Every `stride`-th sample and
// the last.
void print_demo_path(const PlannerConfig& config, int stride, std::ostream& out);

}  // namespace dmpfield::replay
