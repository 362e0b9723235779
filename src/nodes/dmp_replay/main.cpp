// SPDX-License-Identifier: BSD-3-Clause
// dmp-replay: the planner re-run on a recorded LCM log (see replay.hpp); tools/replay runs it.
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include <unistd.h>

#include "common/command_line.hpp"
#include "common/program_version.hpp"
#include "dmp_replay/replay.hpp"

namespace {

constexpr char kUsage[] =
    "usage: dmp-replay --log FILE --config CONFIG [--check]\n"
    "       dmp-replay --demo-path CONFIG\n"
    "  --log FILE        LCM log of a run (lcm-logger, tools/launch --log)\n"
    "  --config CONFIG   the planner configuration the run used\n"
    "  --check           exit 1 when a replayed command differs from the recorded one by more\n"
    "                    than 1e-9 rad/s, or the log cannot be replayed exactly\n"
    "  --demo-path CONFIG  print the demonstrated flange path (t,x,y,z,qw,qx,qy,qz) and exit\n"
    "Exit codes: 0, 1 (--check failed; runtime errors), 2 (bad command line or configuration).\n";

constexpr int kDemoStride = 10;  // samples of the demonstration per printed row

}  // namespace

int main(int argc, char** argv) {
  if (dmpfield::nodes::print_version(argc, argv, "dmp-replay")) return 0;
  using namespace dmpfield;
  std::string log_path;
  std::string config_path;
  bool check = false;
  bool demo = false;
  try {
    const nodes::CommandLine command_line(argc, argv, {"--log", "--config", "--demo-path"},
                                          {"--check", "--help"});
    if (command_line.has("--help")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    demo = command_line.has("--demo-path");
    if (demo) {
      config_path = command_line.text("--demo-path", "");
    } else {
      if (!command_line.has("--log")) {
        throw std::invalid_argument("--log: missing, expected an LCM log file");
      }
      if (!command_line.has("--config")) {
        throw std::invalid_argument("--config: missing, expected the run's planner configuration");
      }
      log_path = command_line.text("--log", "");
      config_path = command_line.text("--config", "");
    }
    check = command_line.has("--check");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s\n", nodes::usage_error_line("dmp-replay", e.what(), kUsage).c_str());
    return 2;
  }
  PlannerConfig config;
  try {
    config = load_planner_config(config_path);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "dmp-replay: %s\n", e.what());
    return 2;
  }
  try {
    if (demo) {
      replay::print_demo_path(config, kDemoStride, std::cout);
      return 0;
    }
    // The node logs its progress lines to stdout, as dmp-planner does: here they would only
    // repeat the recorded run, so stdout goes to /dev/null while it runs.
    std::cout.flush();
    std::fflush(stdout);
    const int saved = dup(STDOUT_FILENO);
    if (saved < 0 || std::freopen("/dev/null", "w", stdout) == nullptr) {
      throw std::runtime_error("cannot redirect stdout");
    }
    const replay::ReplayResult result = replay::replay_log(config, log_path);
    std::fflush(stdout);
    dup2(saved, STDOUT_FILENO);
    close(saved);
    replay::print_summary(result, std::cout);
    if (!check) return 0;
    const bool exact = result.exact();
    std::printf("replay: check %s\n", exact ? "passed" : "FAILED");
    return exact ? 0 : 1;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "dmp-replay: %s: %s\n", config_path.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dmp-replay: error: %s\n", e.what());
    return 1;
  }
}
