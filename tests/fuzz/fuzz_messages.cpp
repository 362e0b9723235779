// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the receive-and-check path of every message type the nodes subscribe to.
// The first input byte picks the message type (modulo 7: IIWA_STATUS, IIWA_COMMAND, OBSTACLES,
// PLANNER_GOAL, Drake's lcmt_iiwa_status and lcmt_iiwa_command of --protocol drake, and
// PLANNER_STATE, which dmp-monitor reads), the rest are the received bytes. Each goes through the
// same receive_* check (or decode_message) the nodes use; the first four then through
// PlannerNode's handler (a planner on memq://, so a message that passes the checks is also
// applied and ticked on). Properties: no crash, no sanitizer report, no exception; a message that
// passes its check holds only finite numbers where required; the tick after any accepted input
// commands only finite velocities within the limits; every obstacle applied is valid, its solid
// too (a box, capsule or plane with its parameters in range). The bytes of the four signed types go
// through a keyed receiver's authentication (message_auth.hpp): none may pass (a forgery).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/bounded_decode.hpp"
#include "common/message_auth.hpp"
#include "common/message_checks.hpp"
#include "common/obstacle_messages.hpp"
#include "dmp_planner/planner_node.hpp"
#include "dmpfield/planner_state_t.hpp"

namespace {

using namespace dmpfield;

struct Harness {
  Harness()
      : lcm("memq://"),
        node(load_planner_config(std::string(DMPFIELD_SOURCE_DIR) +
                                 "/config/iiwa_6dof_obstacle.yaml"),
             lcm, log) {}
  lcm::LCM lcm;
  nodes::AsyncLog log;
  planner_node::PlannerNode node;
};

Harness& harness() {
  static Harness* h = new Harness();  // lives for the whole fuzzing process
  return *h;
}

[[noreturn]] void property_failed(const char* what) {
  std::fprintf(stderr, "fuzz_messages: property failed: %s\n", what);
  std::abort();
}

void require_finite(const std::vector<double>& values, const char* what) {
  for (double v : values) {
    if (!std::isfinite(v)) property_failed(what);
  }
}

void check_command(const Harness& h) {
  const iiwa_command_t& command = h.node.command();
  const SerialChain& chain = h.node.planner().chain();
  for (int j = 0; j < command.num_joints; ++j) {
    const double v = command.joint_velocity[j];
    if (!std::isfinite(v)) property_failed("non-finite command");
    if (std::fabs(v) > chain.velocity_limits()[j]) property_failed("command above its limit");
  }
}

// Every obstacle the planner holds is valid, and so is its solid (every shape, issue 18).
void check_obstacles(const Harness& h) {
  const ObstacleSet& set = h.node.planner().obstacles();
  for (int slot = 0; slot < ObstacleSet::kCapacity; ++slot) {
    if (!set.active(slot)) continue;
    const Obstacle o = set.at(slot, h.node.planner().clock());
    if (!o.is_valid()) property_failed("an invalid obstacle was applied");
    if (o.position.size() == 3 && !obstacle_shape(o).is_valid()) {
      property_failed("an obstacle with an invalid solid was applied");
    }
  }
}

nodes::MessageVerifier& keyed_receiver() {
  static const unsigned char key[32] = {7, 1, 7};
  static nodes::MessageVerifier* verifier =
      new nodes::MessageVerifier(std::make_shared<const nodes::MessageKey>(key, 32), true);
  return *verifier;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  Harness& h = harness();
  const int kind = data[0] % 7;
  const void* bytes = data + 1;
  const int n = static_cast<int>(size - 1);
  static const char* const kChannels[] = {"IIWA_STATUS", "IIWA_COMMAND", "OBSTACLES",
                                          "PLANNER_GOAL"};
  if (kind < 4 &&
      keyed_receiver().authenticate(kChannels[kind], bytes, n, nodes::unix_utime_now()).ok()) {
    property_failed("unsigned bytes passed a keyed receiver's authentication");
  }
  switch (kind) {
    case 0: {
      iiwa_status_t status;
      if (nodes::receive_iiwa_status(bytes, n, 7, status).ok()) {
        require_finite(status.joint_position_measured,
                       "accepted status with a non-finite position");
      }
      h.node.handle_status(bytes, n, 0.0);
      if (h.node.status_pending()) {
        h.node.tick(0.0, 0.0);
        check_command(h);
      }
      break;
    }
    case 1: {
      iiwa_command_t command;
      if (nodes::receive_iiwa_command(bytes, n, 7, command).ok()) {
        require_finite(command.joint_velocity, "accepted command with a non-finite velocity");
      }
      break;
    }
    case 2: {
      h.node.handle_obstacles(bytes, n, nodes::unix_utime_now());
      check_obstacles(h);
      break;
    }
    case 3: {
      h.node.handle_goal(bytes, n);
      break;
    }
    case 4: {
      ::drake::lcmt_iiwa_status status;
      if (nodes::receive_drake_iiwa_status(bytes, n, 7, status).ok()) {
        require_finite(status.joint_position_measured,
                       "accepted Drake status with a non-finite position");
      }
      break;
    }
    case 5: {
      ::drake::lcmt_iiwa_command command;
      if (nodes::receive_drake_iiwa_command(bytes, n, 7, command).ok()) {
        require_finite(command.joint_position, "accepted Drake command with a non-finite position");
      }
      break;
    }
    case 6: {
      planner_state_t state;
      nodes::decode_message(state, bytes, n);
      break;
    }
  }
  return 0;
}
