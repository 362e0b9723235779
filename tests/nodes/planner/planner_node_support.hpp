// SPDX-License-Identifier: BSD-3-Clause
// Shared helpers of the in-process dmp-planner node tests (planner_node_test.cpp,
// planner_node_refusals_test.cpp): OBSTACLES messages built and encoded as a sender would.
#pragma once

#include <cstdint>
#include <vector>

#include "dmpfield/obstacles_t.hpp"

namespace dmpfield::test {

// The bytes of message, as LCM carries them (handle_obstacles takes them).
inline std::vector<std::uint8_t> encode(const obstacles_t& message) {
  std::vector<std::uint8_t> bytes(message.getEncodedSize());
  message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

// One ADD_OR_UPDATE of id 3: r 0.05 m at [0.5, 0, 0.9] m moving at 0.2 m/s along x, stamped
// utime (us); no sender stamp.
inline obstacles_t one_moving_obstacle(std::int64_t utime) {
  obstacles_t message{};
  message.utime = utime;
  message.num_obstacles = 1;
  message.obstacles.resize(1);
  obstacle_t& o = message.obstacles[0];
  o.id = 3;
  o.action = obstacle_t::ADD_OR_UPDATE;
  o.position[0] = 0.5;
  o.position[1] = 0.0;
  o.position[2] = 0.9;
  o.velocity[0] = 0.2;
  o.radius = 0.05;
  return message;
}

}  // namespace dmpfield::test
