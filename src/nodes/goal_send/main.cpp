// SPDX-License-Identifier: BSD-3-Clause
// goal-send: publishes one planner_goal_t on PLANNER_GOAL, a new goal for dmp-planner's DMP.
#include <time.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/channels.hpp"
#include "common/command_line.hpp"
#include "common/message_auth.hpp"
#include "common/message_checks.hpp"
#include "common/program_version.hpp"
#include "common/sender.hpp"
#include "dmpfield/planner_goal_t.hpp"

namespace {

constexpr char kUsage[] =
    "usage: goal-send --position x,y,z [--orientation w,x,y,z] [--key FILE] [--lcm-url URL]\n"
    "       goal-send --stop | --amplitude R [--key FILE] [--lcm-url URL]\n"
    "Publishes one planner_goal_t on PLANNER_GOAL: the flange's new goal position (m, world)\n"
    "and, optionally, orientation (unit quaternion, scalar first); without it the planner keeps\n"
    "its orientation goal (a rhythmic task takes the position as its new anchor). --stop: the\n"
    "rhythmic task ends its cycle at the anchor, at rest (command STOP). --amplitude R: its\n"
    "amplitude factor becomes R in [0, 10] (1: as demonstrated), without a step (AMPLITUDE). --key "
    "FILE: sign it with the shared key (the planner's --key or\n"
    "planner.key_file; docs/security.md, \"Who may command the arm\"). Exit codes: 0 sent,\n"
    "2 bad command line or key file, 1 LCM failure.\n";

}  // namespace

int main(int argc, char** argv) {
  if (dmpfield::nodes::print_version(argc, argv, "goal-send")) return 0;
  using namespace dmpfield;
  planner_goal_t goal{};
  std::string url;
  std::shared_ptr<const nodes::MessageKey> key;
  try {
    const nodes::CommandLine command_line(
        argc, argv, {"--position", "--orientation", "--amplitude", "--key", "--lcm-url"},
        {"--help", "--stop"});
    if (command_line.has("--help")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    const int commands = static_cast<int>(command_line.has("--position")) +
                         static_cast<int>(command_line.has("--stop")) +
                         static_cast<int>(command_line.has("--amplitude"));
    if (commands != 1) {
      throw std::invalid_argument(
          "expected exactly one of --position x,y,z (m), --stop and --amplitude R");
    }
    if (command_line.has("--orientation") && !command_line.has("--position")) {
      throw std::invalid_argument("--orientation: only with --position");
    }
    if (command_line.has("--stop")) goal.command = planner_goal_t::STOP;
    if (command_line.has("--amplitude")) {
      goal.command = planner_goal_t::AMPLITUDE;
      goal.amplitude = command_line.number("--amplitude", 1.0, 0.0, nodes::kMaxGoalAmplitude);
    }
    const std::array<double, 3> position = command_line.vector3("--position", {0, 0, 0});
    for (int i = 0; i < 3; ++i) goal.position[i] = position[i];
    goal.orientation[0] = 1.0;
    if (command_line.has("--orientation")) {
      const std::vector<double> q =
          nodes::parse_numbers("--orientation", command_line.text("--orientation", ""), 4);
      for (int i = 0; i < 4; ++i) goal.orientation[i] = q[i];
      goal.has_orientation = true;
    }
    const nodes::MessageCheck check = nodes::check_planner_goal(goal);
    if (!check.ok()) throw std::invalid_argument(nodes::describe(check));
    url = nodes::lcm_url(command_line);
    key = nodes::key_option(command_line);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s\n", nodes::usage_error_line("goal-send", e.what(), kUsage).c_str());
    return 2;
  }
  lcm::LCM lcm(url);
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  goal.utime = static_cast<std::int64_t>(now.tv_sec) * 1000000 + now.tv_nsec / 1000;
  nodes::SenderStamp().stamp(goal);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(goal.getEncodedSize()));
  const int size = nodes::encode_signed(goal, bytes.data(), static_cast<int>(bytes.size()),
                                        nodes::kPlannerGoalChannel, key.get(), goal.utime);
  if (!lcm.good() || size < 0 || lcm.publish(nodes::kPlannerGoalChannel, bytes.data(), size) != 0) {
    std::fprintf(stderr, "goal-send: publishing %s failed (LCM URL '%s')\n",
                 nodes::kPlannerGoalChannel, url.c_str());
    return 1;
  }
  return 0;
}
