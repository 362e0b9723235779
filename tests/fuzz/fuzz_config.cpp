// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: configuration loading. The input is a YAML text read as a planner experiment
// (dmp, demo, obstacles, planner sections; csv demonstrations are read relative to a scratch
// folder that holds the input itself as `demo.csv`, so the CSV reader is fuzzed too).
// Property: every input either parses or ends in dmpfield::ConfigError; any other exception, a
// crash, a sanitizer report, a hang or an unbounded allocation is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/planner_config.hpp"

namespace {

const std::string& scratch_dir() {
  static const std::string dir = [] {
    char pattern[] = "/tmp/dmpfield_fuzz_config_XXXXXX";
    if (mkdtemp(pattern) == nullptr) std::abort();
    return std::string(pattern);
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  {
    std::ofstream csv(scratch_dir() + "/demo.csv", std::ios::binary | std::ios::trunc);
    csv << text;
  }
  try {
    const dmpfield::ConfigNode root =
        dmpfield::ConfigNode::parse(text, scratch_dir() + "/experiment.yaml");
    dmpfield::parse_planner_config(root);
  } catch (const dmpfield::ConfigError&) {
  }
  try {  // the same bytes as a CSV demonstration
    dmpfield::parse_planner_config(dmpfield::ConfigNode::parse(
        "demo: {type: csv, path: demo.csv}\ndmp: {}\nplanner: {mode: position}\n",
        scratch_dir() + "/csv.yaml"));
  } catch (const dmpfield::ConfigError&) {
  }
  return 0;
}
