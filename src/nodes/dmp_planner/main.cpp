// SPDX-License-Identifier: BSD-3-Clause
// dmp-planner: the 1 kHz DMP planner over LCM (see planner_node.hpp).
#include <cstdio>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>

#include "common/command_line.hpp"
#include "common/message_auth.hpp"
#include "common/program_version.hpp"
#include "dmp_planner/planner_node.hpp"
#include "dmpfield/config/planner_config.hpp"

namespace {

constexpr char kUsage[] =
    "usage: dmp-planner --config FILE [--lcm-url URL] [--lockstep] [--rt-priority N]\n"
    "                   [--protocol dmpfield|drake] [--status-channel C] [--command-channel C]\n"
    "                   [--key FILE]\n"
    "       dmp-planner --print-schema [TABLE]\n"
    "  --config FILE   planner configuration (dmp, demo, obstacles, planner sections)\n"
    "  --lcm-url URL   LCM URL (default: $LCM_DEFAULT_URL or LCM's multicast default)\n"
    "  --lockstep      one tick per IIWA_STATUS instead of a fixed-rate clock\n"
    "  --rt-priority N run under SCHED_FIFO priority N (1..99; needs root or CAP_SYS_NICE)\n"
    "  --protocol P    overrides planner.protocol: dmpfield (iiwa_status_t, velocity commands)\n"
    "                  or drake (drake.lcmt_iiwa_status every 5 ms, one position command each)\n"
    "  --status-channel C   channel of the arm's status (default IIWA_STATUS)\n"
    "  --command-channel C  channel of the commands (default IIWA_COMMAND)\n"
    "  --key FILE      the nodes' shared key file (tools/keygen): sign what the planner sends and\n"
    "                  accept only messages signed with it (not with drake); overrides\n"
    "                  planner.key_file\n"
    "  --print-schema  prints the keys of a planner file as Markdown tables (config/README.md;\n"
    "                  TABLE: one of them) and exits\n"
    "Subscribes IIWA_STATUS, OBSTACLES, PLANNER_GOAL; publishes IIWA_COMMAND, PLANNER_STATE.\n"
    "Exit codes: 0 after SIGINT or SIGTERM, 2 for a bad command line, configuration or key\n"
    "file, 1 for other errors.\n";

}  // namespace

int main(int argc, char** argv) {
  if (dmpfield::nodes::print_version(argc, argv, "dmp-planner")) return 0;
  using namespace dmpfield;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  if (argc >= 2 && std::string(argv[1]) == "--print-schema" && argc <= 3) {
    return print_schema("dmp-planner", planner_schema_tables(), argc == 3 ? argv[2] : "", std::cout,
                        std::cerr);
  }
  planner_node::Options options;
  std::optional<RobotProtocol> protocol;
  try {
    const nodes::CommandLine command_line(argc, argv,
                                          {"--config", "--lcm-url", "--rt-priority", "--protocol",
                                           "--status-channel", "--command-channel", "--key"},
                                          {"--lockstep", "--help"});
    if (command_line.has("--help")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (!command_line.has("--config")) {
      throw std::invalid_argument("--config: missing, expected the planner configuration file");
    }
    options.config_path = command_line.text("--config", "");
    options.lcm_url = nodes::lcm_url(command_line);
    options.lockstep = command_line.has("--lockstep");
    options.realtime_priority = static_cast<int>(command_line.integer("--rt-priority", 0, 0, 99));
    if (command_line.has("--protocol")) {
      protocol = parse_robot_protocol(command_line.text("--protocol", ""), "--protocol");
    }
    options.link.status_channel =
        command_line.text("--status-channel", options.link.status_channel);
    options.link.command_channel =
        command_line.text("--command-channel", options.link.command_channel);
    options.key = nodes::key_option(command_line);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s\n", nodes::usage_error_line("dmp-planner", e.what(), kUsage).c_str());
    return 2;
  }
  PlannerConfig config;
  try {
    config = load_planner_config(options.config_path);
    if (protocol) config.planner.protocol = *protocol;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "dmp-planner: %s\n", e.what());
    return 2;
  }
  if (!options.key && !config.planner.key_file.empty()) {
    try {
      options.key = nodes::load_message_key(config.planner.key_file);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "dmp-planner: %s: planner.key_file = %s: %s\n",
                   options.config_path.c_str(), config.planner.key_file.c_str(), e.what());
      return 2;
    }
  }
  if (options.key && config.planner.protocol == RobotProtocol::kDrake) {
    std::fprintf(stderr, "dmp-planner: %s\n", nodes::kDrakeKeyRefusal);
    return 2;
  }
  try {
    return planner_node::run(config, options);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "dmp-planner: %s: %s\n", options.config_path.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dmp-planner: error: %s\n", e.what());
    return 1;
  }
}
