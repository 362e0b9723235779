// The closed loop under faults of the channel and of the network, with real processes over LCM
// multicast in a private network namespace (ctest runs the binary under tools/netns-run). Every
// status the test's bus or dmp-monitor sees is checked against the arm's limits (the shared
// plumbing does it):
// - a lossy channel: iiwa-sim drops 20 % of its IIWA_STATUS messages at random (--drop-status);
//   the arm still reaches the goal around the obstacle without contact;
// - two hosts: the simulator in a network namespace of its own, joined to the planner's by a veth
//   pair, LCM at ttl=1 (one hop); the closed loop reaches its goal as on one host.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "integration/integration_support.hpp"
#include "lcm_test_support.hpp"
#include "nodes/process.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::planner_state_t;
using dmpfield::test::ChildProcess;
using dmpfield::test::FlatJson;
using dmpfield::test::LaunchResult;
using dmpfield::test::LcmTestBus;
using dmpfield::test::repo_path;
using dmpfield::test::Script;

constexpr double kGoalPosition = 5e-3;  // m

// Runs a shell command line; fails the test unless it exits 0.
void shell(const std::string& command) {
  const int code = std::system(command.c_str());
  if (code != 0) {
    std::fprintf(stderr, "'%s' failed (%d)\n", command.c_str(), code);
    fail();
  }
}

void lossy_status_channel(void**) {
  const LaunchResult run =
      dmpfield::test::launch(repo_path("config/iiwa_6dof_obstacle.yaml"),
                             {"--lockstep", "--sim-arg", "--drop-status", "--sim-arg", "0.2"});
  const FlatJson& s = run.summary;
  assert_int_equal(run.exit_code, 0);
  assert_string_equal(s.text("state").c_str(), "done");
  assert_int_equal(static_cast<long long>(s.number("contacts")), 0);
  assert_true(s.number("min_arm_clearance_m") > 0.0);
  ASSERT_BELOW(s.number("goal_position_error_m"), kGoalPosition);
  assert_int_equal(static_cast<long long>(s.number("watchdog_engaged_count")), 0);
  // About 80 % of the 1 kHz statuses arrived (the monitor saw them), and the planner answered
  // only those: one command per status received.
  const double steps = 1000.0 * s.number("duration_s");
  const double received = s.number("statuses");
  std::fprintf(stderr, "%.0f statuses received of %.0f steps (%.1f %%)\n", received, steps,
               100.0 * received / steps);
  ASSERT_BELOW(0.75 * steps, received);
  ASSERT_BELOW(received, 0.85 * steps);
  ASSERT_NEAR(s.number("commands_sent"), received, 0.02 * received);
  const std::string sim_log = dmpfield::test::read_text(s.text("run_dir") + "/iiwa-sim.log");
  assert_true(sim_log.find("statuses dropped)") != std::string::npos);
}

// Two hosts: this namespace (the planner's, and the test's bus) and a new one for the simulator,
// joined by a veth pair with addresses 10.231.0.1 and .2; multicast routed over the veth.
void two_hosts_over_veth(void**) {
  const std::string url = "udpm://239.255.76.67:7667?ttl=1";
  // The simulator's host: a new network namespace that sets up its end of the veth pair once
  // this namespace has moved it in, then becomes iiwa-sim.
  const std::string sim_host =
      "until ip link show veth-sim >/dev/null 2>&1; do sleep 0.02; done; "
      "ip link set lo up && ip addr add 10.231.0.2/24 dev veth-sim && "
      "ip link set veth-sim up multicast on && ip route add 224.0.0.0/4 dev veth-sim && "
      "exec \"$0\" \"$@\"";
  Script sim("/usr/bin/unshare",
             {"-n", "sh", "-c", sim_host, dmpfield::test::bin_path("iiwa-sim"), "--config",
              repo_path("config/sim.yaml"), "--lockstep", "--lcm-url", url});
  // Wait until unshare exec'd sh in the new namespace, then move the simulator's end there.
  const std::string pid = std::to_string(sim.pid());
  shell("for i in $(seq 200); do [ \"$(readlink /proc/" + pid +
        "/ns/net)\" != \"$(readlink /proc/self/ns/net)\" ] && exit 0; sleep 0.02; done; exit 1");
  shell("ip link add veth-planner type veth peer name veth-sim && ip link set veth-sim netns " +
        pid + " && ip addr add 10.231.0.1/24 dev veth-planner && " +
        "ip link set veth-planner up multicast on && " +
        "ip route replace 224.0.0.0/4 dev veth-planner");
  // Created once multicast goes over the veth (LCM joins the group on the route's interface).
  LcmTestBus bus;  // LCM's default URL: it only listens
  ChildProcess planner(
      "dmp-planner",
      {"--config", repo_path("config/iiwa_6dof.yaml"), "--lockstep", "--lcm-url", url}, false);
  const bool done = bus.wait_until(
      [&bus] {
        return bus.has_state() && (bus.state().state == planner_state_t::DONE ||
                                   bus.state().state == planner_state_t::FAULT);
      },
      120.0);
  assert_true(done);
  assert_int_equal(bus.state().state, planner_state_t::DONE);
  ASSERT_BELOW(bus.state().goal_position_error, kGoalPosition);
  assert_int_equal(bus.status().contacts_total, 0);
  assert_int_equal(bus.status().commands_rejected, 0);
  // The statuses came over the veth from the other namespace: the simulator ran there.
  assert_true(bus.status().sim_time > 5.0);
  std::fprintf(stderr,
               "two hosts: done at sim time %.3f s, goal error %.2e m, max |qd|/limit %.3f\n",
               bus.status().sim_time, bus.state().goal_position_error, bus.limits().max_ratio());
  assert_int_equal(planner.stop(), 0);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(lossy_status_channel),
    cmocka_unit_test(two_hosts_over_veth))
// clang-format on
