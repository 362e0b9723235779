// SPDX-License-Identifier: BSD-3-Clause
// Whole-arm avoidance with the real processes (dmp-planner, iiwa-sim, dmp-monitor, obstacle-send)
// over LCM multicast in a private network namespace (ctest runs the binary under
// tools/netns-run):
// - iiwa_elbow_obstacle.yaml: a sphere moving at 0.1 m/s straight at link 4. With the arm
//   avoidance off there are contacts; on, none, the arm's clearance stays at least the safety
//   distance minus 5 mm and the goal is reached;
// - iiwa_link_in_the_way.yaml: a static sphere where link 3 swings out, away from the flange's
//   path; off: contacts; on: none and the goal is reached;
// - iiwa_crossing_obstacle.yaml: a sphere sent with obstacle-send --rate 50 crosses the
//   workspace through the arm at 0.2 m/s (real time: obstacle-send moves it on the wall clock);
//   no contact, and the goal is reached after it has passed.
// - iiwa_detour.yaml: two spheres that hold link 5 short of the goal pose while the DMP waits
//   at its goal (stalled without planner.arm_detour); with it the planner's worker thread plans a
//   joint path round them and the arm follows it: done, no contact, the planner's log names the
//   detour.
// Every run that reaches its goal without a detour is done by 1.7 tau of DMP time.
#include <string>
#include <vector>

#include "integration/integration_support.hpp"
#include "lcm_test_support.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::test::ChildProcess;
using dmpfield::test::LaunchResult;
using dmpfield::test::LcmTestBus;
using dmpfield::test::repo_path;

constexpr double kSafetyDistance = 0.03;  // m, planner.arm_avoidance's default
constexpr double kTau = 10.0;             // s, iiwa_6dof.yaml's motion

using dmpfield::test::avoidance_off;
using dmpfield::test::expect_arm_hit;

// The shared judgement, and the flange's deviation from its DMP reported
// (PLANNER_STATE.flange_deviation).
void expect_avoided(const LaunchResult& run, double min_clearance) {
  dmpfield::test::expect_arm_avoided(run, min_clearance, kTau);
  assert_true(run.summary.number("max_flange_deviation_m") > 0.0);
}

// The shared judgement, and the links' safety never overrode the flange task.
void expect_hit(const LaunchResult& run) {
  expect_arm_hit(run);
  ASSERT_NEAR(run.summary.number("safety_overrides"), 0.0, 0.0);
}

void elbow_obstacle_is_avoided(void**) {
  expect_avoided(
      dmpfield::test::launch(repo_path("config/iiwa_elbow_obstacle.yaml"), {"--lockstep"}),
      kSafetyDistance - 5e-3);
}

void elbow_obstacle_hits_without_arm_avoidance(void**) {
  expect_hit(dmpfield::test::launch(avoidance_off("iiwa_elbow_obstacle.yaml"), {"--lockstep"}));
}

void link_in_the_way_is_avoided(void**) {
  expect_avoided(
      dmpfield::test::launch(repo_path("config/iiwa_link_in_the_way.yaml"), {"--lockstep"}), 0.0);
}

void held_arm_takes_its_detour(void**) {
  const LaunchResult run =
      dmpfield::test::launch(repo_path("config/iiwa_detour.yaml"), {"--lockstep"});
  const auto& s = run.summary;
  assert_int_equal(run.exit_code, 0);
  assert_string_equal(s.text("state").c_str(), "done");
  assert_int_equal(static_cast<long long>(s.number("contacts")), 0);
  assert_true(s.number("min_arm_clearance_m") > 0.0);
  ASSERT_BELOW(s.number("goal_position_error_m"), 5e-3);
  ASSERT_BELOW(s.number("goal_orientation_error_rad"), 0.02);
  ASSERT_BELOW(s.number("max_velocity_ratio"), 1.0 + 1e-9);
  assert_int_equal(static_cast<long long>(s.number("messages_rejected")), 0);
  const std::string log =
      dmpfield::test::read_text(dmpfield::test::last_run_dir() + "/dmp-planner.log");
  assert_true(log.find("dmp-planner: detour 1 planned") != std::string::npos);
}

void link_in_the_way_hits_without_arm_avoidance(void**) {
  expect_hit(dmpfield::test::launch(avoidance_off("iiwa_link_in_the_way.yaml"), {"--lockstep"}));
}

// From y = -0.8 m along x = -0.1 m, z = 0.7 m at 0.2 m/s for 8 s, sent 1 s into the DMP: it
// meets the elbow about 5 s into the DMP and passes the arm's final pose before the end.
void crossing_obstacle_passes_without_contact(void**) {
  LcmTestBus bus;
  dmpfield::test::Script run =
      dmpfield::test::start_launch(repo_path("config/iiwa_crossing_obstacle.yaml"), {});
  bus.wait_running(1.0);
  ChildProcess send("obstacle-send",
                    {"--id", "3", "--position", "-0.1,-0.8,0.7", "--velocity", "0,0.2,0",
                     "--radius", "0.05", "--rate", "50", "--duration", "8", "--lifetime", "0.5"},
                    false);
  assert_true(bus.wait_until([&bus] { return bus.state().num_obstacles == 1; }, 10.0));
  assert_int_equal(send.wait(20.0), 0);
  const LaunchResult result = dmpfield::test::finish_launch(run);
  // In real time the sphere can pass a little below the safety distance (it moves faster than
  // the damper lets a link approach): never into a link.
  expect_avoided(result, 0.0);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(elbow_obstacle_is_avoided),
    cmocka_unit_test(elbow_obstacle_hits_without_arm_avoidance),
    cmocka_unit_test(link_in_the_way_is_avoided),
    cmocka_unit_test(link_in_the_way_hits_without_arm_avoidance),
    cmocka_unit_test(held_arm_takes_its_detour),
    cmocka_unit_test(crossing_obstacle_passes_without_contact))
// clang-format on
