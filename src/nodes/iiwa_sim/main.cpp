// SPDX-License-Identifier: BSD-3-Clause
// iiwa-sim: ODE simulation of the KUKA iiwa over LCM (see sim_node.hpp).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>

#include "common/command_line.hpp"
#include "common/message_auth.hpp"
#include "common/program_version.hpp"
#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/data_dir.hpp"
#include "iiwa_sim/sim_config.hpp"
#include "iiwa_sim/sim_node.hpp"

namespace {

constexpr char kUsage[] =
    "usage: iiwa-sim [--config FILE] [--obstacles FILE] [--lcm-url URL] [--lockstep]\n"
    "                [--rt-priority N] [--drop-status FRACTION] [--protocol dmpfield|drake]\n"
    "                [--status-channel C] [--command-channel C] [--key FILE]\n"
    "       iiwa-sim --print-schema [TABLE]\n"
    "  --config FILE   simulator configuration (default sim.yaml of the data folder:\n"
    "                  <repo>/config, or <prefix>/share/dmpfield when installed)\n"
    "  --obstacles FILE  permanent obstacles: the `obstacles` list of an experiment file\n"
    "  --lcm-url URL   LCM URL (default: $LCM_DEFAULT_URL or LCM's multicast default)\n"
    "  --lockstep      step only when the command answering the last status arrived\n"
    "  --rt-priority N run under SCHED_FIFO priority N (1..99; needs root or CAP_SYS_NICE)\n"
    "  --drop-status FRACTION  do not send this share (0..1) of the statuses, drawn at random\n"
    "                  with a fixed seed (a lossy channel, for tests)\n"
    "  --protocol P    dmpfield (default: iiwa_status_t every status_every_n_steps, velocity\n"
    "                  commands) or drake (drake.lcmt_iiwa_status every 5 ms, position commands,\n"
    "                  as drake-iiwa-driver)\n"
    "  --status-channel C   channel of the status (default IIWA_STATUS)\n"
    "  --command-channel C  channel of the commands (default IIWA_COMMAND)\n"
    "  --key FILE      the nodes' shared key file (tools/keygen): sign every status and accept\n"
    "                  only commands and obstacles signed with it (not with drake); overrides\n"
    "                  key_file of the configuration\n"
    "  --print-schema  prints the keys of the configuration file as Markdown tables\n"
    "                  (config/README.md; TABLE: top, obstacle_bounds or table) and exits\n"
    "Subscribes IIWA_COMMAND and OBSTACLES, publishes IIWA_STATUS. Exit codes: 0 after SIGINT or\n"
    "SIGTERM, 2 for a bad command line, configuration or key file, 1 for other errors.\n";

}  // namespace

int main(int argc, char** argv) {
  if (dmpfield::nodes::print_version(argc, argv, "iiwa-sim")) return 0;
  using namespace dmpfield;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  if (argc >= 2 && std::string(argv[1]) == "--print-schema" && argc <= 3) {
    return print_schema("iiwa-sim", sim::sim_schema_tables(), argc == 3 ? argv[2] : "", std::cout,
                        std::cerr);
  }
  sim::SimNodeOptions options;
  std::string path;
  std::string obstacles;
  try {
    const nodes::CommandLine command_line(
        argc, argv,
        {"--config", "--obstacles", "--lcm-url", "--rt-priority", "--drop-status", "--protocol",
         "--status-channel", "--command-channel", "--key"},
        {"--lockstep", "--help"});
    if (command_line.has("--help")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    path = command_line.text("--config", data_dir() + "/sim.yaml");
    obstacles = command_line.text("--obstacles", "");
    options.lcm_url = nodes::lcm_url(command_line);
    options.lockstep = command_line.has("--lockstep");
    options.realtime_priority = static_cast<int>(command_line.integer("--rt-priority", 0, 0, 99));
    options.drop_status = command_line.number("--drop-status", 0.0, 0.0, 1.0);
    options.protocol =
        parse_robot_protocol(command_line.text("--protocol", "dmpfield"), "--protocol");
    options.status_channel = command_line.text("--status-channel", options.status_channel);
    options.command_channel = command_line.text("--command-channel", options.command_channel);
    options.key = nodes::key_option(command_line);
    if (options.key && options.protocol == RobotProtocol::kDrake) {
      throw std::invalid_argument(nodes::kDrakeKeyRefusal);
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s\n", nodes::usage_error_line("iiwa-sim", e.what(), kUsage).c_str());
    return 2;
  }
  try {
    // A relative urdf path is also looked up in the repository: the data folder's parent.
    const std::string repository = std::filesystem::path(data_dir()).parent_path().string();
    const sim::SimConfig config = sim::load_sim_config(path, repository);
    if (!options.key && !config.key_file.empty()) {
      try {
        options.key = nodes::load_message_key(config.key_file);
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "iiwa-sim: %s: key_file = %s: %s\n", path.c_str(),
                     config.key_file.c_str(), e.what());
        return 2;
      }
      if (options.protocol == RobotProtocol::kDrake) {
        std::fprintf(stderr, "iiwa-sim: %s\n", nodes::kDrakeKeyRefusal);
        return 2;
      }
    }
    if (!obstacles.empty()) {
      options.obstacles = sim::load_configured_obstacles(obstacles, config.obstacle_bounds);
    }
    return sim::run_sim_node(config, options);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "iiwa-sim: %s\n", e.what());
    return 2;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "iiwa-sim: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "iiwa-sim: error: %s\n", e.what());
    return 1;
  }
}
