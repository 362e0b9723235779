// SPDX-License-Identifier: BSD-3-Clause
// The command line of dmp-scenarios (scenarios.hpp).
#include <cstdio>
#include <exception>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "common/command_line.hpp"
#include "dmp_scenarios/scenarios.hpp"
#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/data_dir.hpp"

namespace dmpfield::scenarios {
namespace {

constexpr const char* kUsage =
    "usage: dmp-scenarios [--count N] [--seed S] [--family F[,F...]] [--method M[,M...]]\n"
    "   [--sweep KEY=V1,V2,...] [--config IIWA.yaml] [--detour on|off] [--json] [--diagnose]\n";

constexpr const char* kHelp =
    "  Seeded random obstacle scenarios, every coupling method on every scenario, in process\n"
    "  (issue 17). Prints a table per family and method: success, collision, stall, timeout\n"
    "  and error rates, median and 5th-percentile minimum clearance (m), median path length\n"
    "  over the demonstration's, largest acceleration (m/s^2) and wall-clock time per rollout.\n"
    "  --count N     scenarios generated per family (default 1000); a scenario whose start or\n"
    "                goal lies inside an obstacle is left out and counted, per reason (iiwa: also\n"
    "                a link inside one at the start configuration, and a goal pose that every\n"
    "                configuration of its self-motion holds only with a link inside a sphere or\n"
    "                within the arm avoidance's safety distance of one)\n"
    "  --seed S      the generator's seed (default 1); the same seed gives the same scenarios\n"
    "  --family F    one, multi, 3d, moving, trap, iiwa (default: all)\n"
    "  --method M    static, dynamic, steering, volumetric, modulation (default: all)\n"
    "  --sweep K=V,..  every run once per value of the obstacle parameter K (lambda, beta,\n"
    "                eta, influence, gamma, steering_beta, modulation_gain, ...)\n"
    "  --config FILE the iiwa family's planner file (default: the data folder's iiwa_6dof.yaml)\n"
    "  --detour on|off  iiwa: planner.arm_detour.enabled for every run (default: the file's):\n"
    "                an arm held while its DMP waits at the goal follows a joint path round the\n"
    "                obstacles to the goal pose, planned between ticks\n"
    "  --json        the whole report as one line of JSON after the table (tools/plot-scenarios)\n"
    "  --diagnose    iiwa: one line per run that did not reach the goal (the planner's state over\n"
    "                its last 0.1 tau, the binding links, the spheres' distances to the free\n"
    "                run) and its class: dmp_held (the DMP itself short of the goal),\n"
    "                on_detour (still on the arm's detour at 2 tau), no_detour (none found),\n"
    "                link_held (a link constraint active), joint_limit, other\n";

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, ',')) parts.push_back(part);
  if (!text.empty() && text.back() == ',') parts.push_back("");
  return parts;
}

Options parse(int argc, const char* const* argv) {
  const nodes::CommandLine line(
      argc, argv, {"--count", "--seed", "--family", "--method", "--sweep", "--config", "--detour"},
      {"--json", "--diagnose"});
  Options o;
  o.count = line.integer("--count", 1000, 1, 100000000);
  o.seed = static_cast<std::uint64_t>(line.integer("--seed", 1, 0, 1LL << 62));
  o.json = line.has("--json");
  o.diagnose = line.has("--diagnose");
  if (line.has("--detour")) {
    const std::string detour = line.text("--detour", "");
    if (detour != "on" && detour != "off") {
      throw std::invalid_argument("--detour: '" + detour + "'; expected on or off");
    }
    o.detour = detour == "on" ? 1 : 0;
  }
  if (line.has("--family")) {
    o.families.clear();
    for (const std::string& name : split(line.text("--family", ""))) {
      bool found = false;
      for (Family f : all_families()) {
        if (name == to_string(f)) {
          o.families.push_back(f);
          found = true;
        }
      }
      if (!found) {
        throw std::invalid_argument("--family: '" + name +
                                    "'; expected one, multi, 3d, moving, trap or iiwa");
      }
    }
  }
  if (line.has("--method")) {
    o.methods.clear();
    for (const std::string& name : split(line.text("--method", ""))) {
      bool found = false;
      for (FieldType m : all_methods()) {
        if (name == to_string(m)) {
          o.methods.push_back(m);
          found = true;
        }
      }
      if (!found) {
        throw std::invalid_argument(
            "--method: '" + name +
            "'; expected static, dynamic, steering, volumetric or modulation");
      }
    }
  }
  if (line.has("--sweep")) {
    const std::string text = line.text("--sweep", "");
    const std::size_t eq = text.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 >= text.size()) {
      throw std::invalid_argument("--sweep: '" + text + "'; expected KEY=V1,V2,...");
    }
    o.sweep_key = text.substr(0, eq);
    Obstacle probe;
    if (!set_parameter(probe, o.sweep_key, 1.0)) {
      std::string keys;
      for (const std::string& k : sweep_keys()) keys += (keys.empty() ? "" : ", ") + k;
      throw std::invalid_argument("--sweep: unknown key '" + o.sweep_key + "'; expected one of " +
                                  keys);
    }
    for (const std::string& v : split(text.substr(eq + 1))) {
      o.sweep_values.push_back(nodes::parse_number("--sweep", v));
    }
  }
  o.iiwa_config = line.text("--config", data_dir() + "/iiwa_6dof.yaml");
  return o;
}

}  // namespace

int main(int argc, const char* const* argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage << kHelp;
      return 0;
    }
  }
  Options options;
  try {
    options = parse(argc, argv);
  } catch (const std::invalid_argument& error) {
    std::cerr << nodes::usage_error_line("dmp-scenarios", error.what(), kUsage) << "\n";
    return 2;
  }
  try {
    const Report report = run(options);
    std::cout << to_table(report);
    if (options.json) std::cout << to_json(report) << "\n";
    std::cout.flush();
    return 0;
  } catch (const std::invalid_argument& error) {
    std::cerr << nodes::usage_error_line("dmp-scenarios", error.what(), kUsage) << "\n";
    return 2;
  } catch (const ConfigError& error) {
    std::cerr << error.what() << "\n";
    return 2;
  } catch (const std::exception& error) {
    std::cerr << "dmp-scenarios: " << error.what() << "\n";
    return 1;
  }
}

}  // namespace dmpfield::scenarios
