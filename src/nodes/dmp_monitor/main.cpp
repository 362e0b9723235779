// SPDX-License-Identifier: BSD-3-Clause
// dmp-monitor: watches one closed-loop run over LCM and reports it as JSON (see monitor_node.hpp).
#include <cstdio>
#include <stdexcept>

#include "common/command_line.hpp"
#include "common/message_auth.hpp"
#include "common/program_version.hpp"
#include "dmp_monitor/monitor_node.hpp"
#include "dmpfield/config/data_dir.hpp"

namespace {

constexpr char kUsage[] =
    "usage: dmp-monitor [--lcm-url URL] [--timeout S] [--quiet] [--urdf FILE]\n"
    "                   [--protocol dmpfield|drake] [--status-channel C] [--command-channel C]\n"
    "                   [--key FILE]\n"
    "  --lcm-url URL   LCM URL (default: $LCM_DEFAULT_URL or LCM's multicast default)\n"
    "  --timeout S     wall time (s, > 0) to wait for the planner's DONE or FAULT (default 120)\n"
    "  --quiet         no progress lines, only the final JSON line\n"
    "  --urdf FILE     the arm's URDF, for the joint limits (default robots/iiwa14.urdf of the\n"
    "                  data folder: <repo>/config, or <prefix>/share/dmpfield when installed)\n"
    "  --protocol P    the status's type: dmpfield (default) or drake (drake.lcmt_iiwa_status,\n"
    "                  without contacts or clearances: the summary has contacts 0, no clearance)\n"
    "  --status-channel C   the arm's status channel (default IIWA_STATUS)\n"
    "  --command-channel C  the commands' channel (default IIWA_COMMAND)\n"
    "  --key FILE      the nodes' shared key: statuses and commands count only when signed with\n"
    "                  it (the others are ignored and counted, monitor_rejected); not with drake\n"
    "Subscribes IIWA_STATUS, PLANNER_STATE, IIWA_COMMAND. Prints a progress line every second\n"
    "and, as its last line, one JSON object summarising the run. Exit codes: 0 when the planner\n"
    "reported DONE and the arm had no contact, 1 otherwise (fault, timeout, contacts, errors), 2\n"
    "for a bad command line or key file.\n";

}  // namespace

int main(int argc, char** argv) {
  if (dmpfield::nodes::print_version(argc, argv, "dmp-monitor")) return 0;
  using namespace dmpfield;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  monitor::MonitorOptions options;
  try {
    const nodes::CommandLine command_line(argc, argv,
                                          {"--lcm-url", "--timeout", "--urdf", "--protocol",
                                           "--status-channel", "--command-channel", "--key"},
                                          {"--quiet", "--help"});
    if (command_line.has("--help")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    options.lcm_url = nodes::lcm_url(command_line);
    options.timeout = command_line.number("--timeout", options.timeout, 1e-3, 1e6);
    options.quiet = command_line.has("--quiet");
    options.protocol =
        parse_robot_protocol(command_line.text("--protocol", "dmpfield"), "--protocol");
    options.status_channel = command_line.text("--status-channel", options.status_channel);
    options.command_channel = command_line.text("--command-channel", options.command_channel);
    options.urdf = command_line.text("--urdf", data_dir() + "/robots/iiwa14.urdf");
    options.key = nodes::key_option(command_line);
    if (options.key && options.protocol == RobotProtocol::kDrake) {
      throw std::invalid_argument(nodes::kDrakeKeyRefusal);
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s\n", nodes::usage_error_line("dmp-monitor", e.what(), kUsage).c_str());
    return 2;
  }
  try {
    return monitor::run_monitor(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dmp-monitor: error: %s\n", e.what());
    return 1;
  }
}
