// SPDX-License-Identifier: BSD-3-Clause
// dmp-planner and iiwa-sim speaking both iiwa protocols on one bus, real processes over LCM
// multicast in a private network namespace (ctest runs the binary under tools/netns-run):
// - both systems on one bus, on their own channels, do not feed each other; a planner on the
//   other protocol's channel rejects every status, names its type (by fingerprint) in a
//   rate-limited log line and never commands.
// Part of test_integration_drake (its main(): drake_loop_test.cpp).
#include <algorithm>
#include <cstdio>
#include <string>

#include "integration/drake_recorder.hpp"
#include "integration/integration_support.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::planner_state_t;
using dmpfield::test::ChildProcess;
using dmpfield::test::kRunTimeout;
using dmpfield::test::Recorder;
using dmpfield::test::repo_path;
using dmpfield::test::Script;
using dmpfield::test::Sim;
using dmpfield::test::start_planner;
using dmpfield::test::start_sim;

// Both systems at once on one bus: the drake pair on DRAKE_IIWA_* channels, the dmpfield pair on
// the defaults. Neither simulator nor planner rejects anything: nothing crossed over.
void protocols_share_a_bus_on_their_own_channels(void**) {
  const std::string config = "iiwa_6dof.yaml";
  Script drake_sim =
      start_sim(Sim::kOde, config, "drake", "DRAKE_IIWA_STATUS", "DRAKE_IIWA_COMMAND");
  Script own_sim = start_sim(Sim::kOde, config, "dmpfield", "IIWA_STATUS", "IIWA_COMMAND");
  Script drake_planner = start_planner(config, "drake", "DRAKE_IIWA_STATUS", "DRAKE_IIWA_COMMAND");
  Script own_planner = start_planner(config, "dmpfield", "IIWA_STATUS", "IIWA_COMMAND");
  Recorder listener("DRAKE_IIWA_STATUS", "DRAKE_IIWA_COMMAND", true, false);
  const auto both_done = [&] {
    return drake_planner.output().find("-> done") != std::string::npos &&
           own_planner.output().find("-> done") != std::string::npos;
  };
  assert_true(listener.wait_until(both_done, kRunTimeout));
  for (Script* script : {&drake_planner, &own_planner, &drake_sim, &own_sim}) {
    assert_int_equal(script->stop(), 0);
  }
  for (Script* planner : {&drake_planner, &own_planner}) {
    const std::string last = dmpfield::test::last_line(planner->output());
    std::fprintf(stderr, "%s\n", last.c_str());
    assert_true(last.find("stopped in state done") != std::string::npos);
    assert_true(last.find(" 0 messages rejected") != std::string::npos);
  }
  assert_true(drake_planner.output().find("drake protocol, status on DRAKE_IIWA_STATUS") !=
              std::string::npos);
  for (Script* sim : {&drake_sim, &own_sim}) {
    const std::string last = dmpfield::test::last_line(sim->output());
    std::fprintf(stderr, "%s\n", last.c_str());
    assert_true(last.find("commands rejected 0") != std::string::npos);
  }
}

// A planner whose status channel carries the other protocol's status: every status rejected,
// the log names its type, the lines are rate-limited, and no command goes out.
void expect_other_protocol_rejected(const std::string& planner_protocol,
                                    const std::string& sim_protocol, const std::string& type) {
  ChildProcess planner(
      "dmp-planner",
      {"--config", repo_path("config/iiwa_6dof.yaml"), "--protocol", planner_protocol}, true);
  Recorder listener("IIWA_SILENT", "IIWA_SILENT", false, false);
  Script sim(dmpfield::test::bin_path("iiwa-sim"), {"--protocol", sim_protocol});
  // The simulator's status (realtime: 1 kHz or 200 Hz) until the planner rejected more than 100
  // (the count it reports; the wait scales with the machine's load, the count does not).
  assert_true(listener.wait_until(
      [&listener] { return listener.last_state().messages_rejected > 100; }, 10.0));
  const planner_state_t state = listener.record().last_state;
  assert_int_equal(planner.stop(), 0);
  const std::string log = planner.read_stderr();
  std::fprintf(stderr, "planner (%s) on a %s status channel: %lld rejected, %lld commands\n%s",
               planner_protocol.c_str(), sim_protocol.c_str(),
               static_cast<long long>(state.messages_rejected),
               static_cast<long long>(state.commands_sent), log.c_str());
  assert_true(state.messages_rejected > 100);
  assert_int_equal(state.commands_sent, 0);
  assert_int_equal(state.state, planner_state_t::WAITING);
  assert_true(log.find("it is a " + type + " message (by its fingerprint)") != std::string::npos);
  assert_true(log.find("a process speaking the other protocol") != std::string::npos);
  const long long lines = std::count(log.begin(), log.end(), '\n');
  ASSERT_BELOW(static_cast<double>(lines), 5.0 + state.messages_rejected / 1000.0 + 3.0);
}

void drake_planner_rejects_dmpfield_status(void**) {
  expect_other_protocol_rejected("drake", "dmpfield", "dmpfield.iiwa_status_t");
}

void dmpfield_planner_rejects_drake_status(void**) {
  expect_other_protocol_rejected("dmpfield", "drake", "drake.lcmt_iiwa_status");
}

}  // namespace

// clang-format off
DMPFIELD_TEST_CASES(
    drake_bus_cases,
    cmocka_unit_test(protocols_share_a_bus_on_their_own_channels),
    cmocka_unit_test(drake_planner_rejects_dmpfield_status),
    cmocka_unit_test(dmpfield_planner_rejects_drake_status))
// clang-format on
