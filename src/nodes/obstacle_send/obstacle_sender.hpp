// SPDX-License-Identifier: BSD-3-Clause
// obstacle-send: publishes obstacles_t messages with one entry on OBSTACLES, once or at a rate
// for a duration, moving the position by velocity * elapsed time.
#pragma once

#include <memory>
#include <string>

#include "common/command_line.hpp"
#include "common/message_auth.hpp"
#include "dmpfield/obstacle_t.hpp"

namespace dmpfield::nodes {

struct ObstacleSendOptions {
  obstacle_t obstacle{};                  // the entry at time 0
  double rate = 0.0;                      // Hz; 0 = publish once
  double duration = 0.0;                  // s of repeated publication (with rate > 0)
  std::string lcm_url;                    // empty: LCM's default
  std::shared_ptr<const MessageKey> key;  // --key FILE: sign every message; null: unsigned
};

// Reads the options below from the command line (throws std::invalid_argument naming the flag,
// value and expectation):
//   --id N (required unless --remove-all), --position x,y,z (m, required for add/update),
//   --velocity vx,vy,vz (m/s, default 0), --radius r (m, >= 0, default 0.05),
//   --field static|dynamic|steering|volumetric|modulation (default: the planner's),
//   --semi-axes a,b,c (m, each > 0, with --field volumetric: an ellipsoid; default the sphere),
//   --lambda L --beta B --eta E
//   --influence P (default: the planner's), --lifetime S (s, >= 0, default 0 = never expires),
//   --rate HZ (0 < HZ <= 10000) with --duration S (> 0), --remove, --remove-all, --lcm-url URL,
//   --key FILE (a key file, message_auth.hpp).
ObstacleSendOptions parse_obstacle_send(const CommandLine& command_line);

// The entry at `elapsed` seconds: position + velocity * elapsed, other fields unchanged.
obstacle_t obstacle_at(const obstacle_t& obstacle, double elapsed);

// Flags obstacle-send accepts, for CommandLine.
const std::vector<std::string>& obstacle_send_options();
const std::vector<std::string>& obstacle_send_switches();

}  // namespace dmpfield::nodes
