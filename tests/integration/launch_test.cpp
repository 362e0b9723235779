// SPDX-License-Identifier: BSD-3-Clause
// tools/launch end to end: every closed-loop experiment config/iiwa_*.yaml runs in lockstep
// (deterministic) to its goal with no contact, within the velocity and position limits;
// iiwa_6dof_obstacle.yaml also in real time. Plus the command lines of tools/launch and
// dmp-monitor. Each case runs in a private network namespace (ctest runs the binary under
// tools/netns-run), where the processes talk over LCM's default multicast URL.
// With DMPFIELD_TEST_KEYED=1 in the environment (ctest's integration_launch_keyed.* cases), every
// run goes through tools/launch --key with a fresh key file: the same closed loops, authenticated,
// must pass the same checks, with nothing refused by the planner, the simulator or the monitor
// (the keyed monitor counts only signed statuses, so an unsigned run would reach no goal).
#include <sys/stat.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "integration/integration_support.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::test::FlatJson;
using dmpfield::test::launch;
using dmpfield::test::LaunchResult;
using dmpfield::test::repo_path;
using dmpfield::test::temp_dir;

constexpr double kGoalPosition = 5e-3;     // m
constexpr double kGoalOrientation = 0.02;  // rad

struct Experiment {
  const char* file;          // under config/
  bool orientation_control;  // the mode controls the flange's orientation (pose, joint)
  bool obstacles;            // the file lists obstacles
  double tau;                // s, the DMP's duration: every run is done by 1.7 tau
};

// Every config/iiwa_*.yaml (every_iiwa_config_has_a_case checks that none is missing).
// iiwa_crossing_obstacle.yaml's sphere is sent live: its case is in arm_avoidance_test.cpp.
// The shaped obstacles' files have theirs in shapes_test.cpp.
const Experiment kExperiments[] = {
    {"iiwa_6dof.yaml", true, false, 10.0},
    {"iiwa_6dof_obstacle.yaml", true, true, 10.0},
    {"iiwa_cartesian.yaml", false, false, 10.0},
    {"iiwa_joint_space.yaml", true, false, 1.5 * M_PI},
    {"iiwa_obstacle_3d.yaml", false, true, 5.0},
    {"iiwa_elbow_obstacle.yaml", true, true, 10.0},
    {"iiwa_link_in_the_way.yaml", true, true, 10.0},
    // The arm's detour ends after 1.7 tau: its case is in arm_avoidance_test.cpp.
    {"iiwa_detour.yaml", true, true, 10.0},
    {"iiwa_crossing_obstacle.yaml", true, false, 10.0},
    // Rhythmic: 10 cycles of 2.5 s (the DMP time of the cycles), then the stop to done.
    {"iiwa_wiping.yaml", true, true, 25.0},
    // The wiping with a sphere crossing it: its case is in rhythmic_bus_test.cpp.
    {"iiwa_wiping_crossing.yaml", true, true, 25.0},
    // dmp: {model: models/reach.json}: T = 3.12 s learned by dmp-learn, time_scale 1.5.
    {"iiwa_taught_reach.yaml", true, false, 1.5 * 3.12},
    // Obstacles of real shape (issue 18): their cases, with the avoidance on and off, are in
    // shapes_test.cpp (integration_shapes).
    {"iiwa_elbow_box.yaml", true, true, 10.0},
    {"iiwa_crossing_capsule.yaml", true, true, 10.0},
    {"iiwa_workcell.yaml", true, true, 10.0},
};

// {"--key", FILE} when the case runs keyed (DMPFIELD_TEST_KEYED=1), else nothing. FILE: 32 random
// bytes, mode 0600, in the test's folder.
std::vector<std::string> key_args() {
  const char* keyed = std::getenv("DMPFIELD_TEST_KEYED");
  if (keyed == nullptr || std::string(keyed) != "1") return {};
  static const std::string path = [] {
    const std::string file = temp_dir() + "/launch.key";
    std::ifstream random("/dev/urandom", std::ios::binary);
    std::ofstream out(file, std::ios::binary);
    for (int i = 0; i < 32; ++i) out.put(static_cast<char>(random.get()));
    out.close();
    chmod(file.c_str(), 0600);
    return file;
  }();
  return {"--key", path};
}

// tools/launch CONFIG args..., keyed when the case is (key_args). timeout_s > 0: tools/launch
// --timeout timeout_s (scaled), waited for 20 s longer; else the defaults of launch().
LaunchResult launch_run(const std::string& config, std::vector<std::string> args,
                        double timeout_s = 0.0) {
  const std::vector<std::string> key = key_args();
  args.insert(args.end(), key.begin(), key.end());
  if (timeout_s <= 0.0) return launch(config, args);
  const double budget = dmpfield::test::scaled(timeout_s);
  args.insert(args.end(), {"--timeout", std::to_string(budget)});
  dmpfield::test::Script script = dmpfield::test::start_launch(config, args);
  return dmpfield::test::finish_launch(script, budget + 20.0);
}

const Experiment& experiment(const std::string& file) {
  for (const Experiment& e : kExperiments) {
    if (file == e.file) return e;
  }
  std::fprintf(stderr, "no experiment %s\n", file.c_str());
  fail();
  return kExperiments[0];
}

// The checks every successful run passes.
void expect_goal_reached(const LaunchResult& run, const Experiment& e) {
  const FlatJson& s = run.summary;
  assert_int_equal(run.exit_code, 0);
  assert_string_equal(s.text("state").c_str(), "done");
  ASSERT_BELOW(s.number("goal_position_error_m"), kGoalPosition);
  if (e.orientation_control) ASSERT_BELOW(s.number("goal_orientation_error_rad"), kGoalOrientation);
  assert_int_equal(static_cast<long long>(s.number("contacts")), 0);
  ASSERT_BELOW(s.number("max_velocity_ratio"), 1.0 + 1e-9);
  assert_true(s.number("max_velocity_ratio") > 0.05);  // it moved
  assert_true(s.number("min_limit_margin_rad") > 0.0);
  if (e.obstacles) {
    assert_true(s.number("min_clearance_m") > 0.0);
    assert_true(s.number("min_arm_clearance_m") > 0.0);
  } else {
    assert_true(s.is_null("min_clearance_m"));
    assert_true(s.is_null("min_arm_clearance_m"));
  }
  assert_int_equal(static_cast<long long>(s.number("commands_rejected")), 0);
  assert_int_equal(static_cast<long long>(s.number("messages_rejected")), 0);
  assert_int_equal(static_cast<long long>(s.number("monitor_rejected")), 0);
  assert_true(s.number("commands_sent") > 1000.0);
  assert_true(s.number("duration_s") > 1.0);
  // Motion that settles: done (at the goal, at rest) by 1.7 tau of DMP time.
  ASSERT_BELOW(s.number("dmp_time_s"), 1.7 * e.tau);
  ASSERT_BELOW(e.tau, s.number("dmp_time_s"));
}

LaunchResult expect_lockstep_run(const std::string& file,
                                 const std::vector<std::string>& extra = {},
                                 double timeout_s = 0.0) {
  std::vector<std::string> args = {"--lockstep"};
  args.insert(args.end(), extra.begin(), extra.end());
  const LaunchResult run = launch_run(repo_path("config/" + file), args, timeout_s);
  expect_goal_reached(run, experiment(file));
  // Lockstep: one command per status and no clock, so no period error and no command missed.
  // (In real time a loaded machine may stall the planner past the watchdog's 50 ms: the arm is
  // then held and the run must still end at the goal without contact, which
  // expect_goal_reached checks; how often that happens is a measurement, not an assertion.)
  assert_int_equal(static_cast<long long>(run.summary.number("watchdog_engaged_count")), 0);
  ASSERT_NEAR(run.summary.number("period_error_p99_us"), 0.0, 0.0);
  assert_int_equal(static_cast<long long>(run.summary.number("overruns")), 0);
  return run;
}

// Also with --log: the LCM log is written and named in the summary; the run folder holds each
// process's output.
void lockstep_iiwa_6dof(void**) {
  const std::string log = temp_dir() + "/iiwa_6dof.lcmlog";
  const LaunchResult run = expect_lockstep_run("iiwa_6dof.yaml", {"--log", log});
  assert_string_equal(run.summary.text("log").c_str(), log.c_str());
  assert_true(std::filesystem::file_size(log) > 100000);
  const std::string run_dir = run.summary.text("run_dir");
  for (const char* name : {"dmp-monitor", "dmp-planner", "iiwa-sim", "dmp-logger"}) {
    assert_true(std::filesystem::exists(run_dir + "/" + name + ".log"));
  }
  const std::string sim_log = dmpfield::test::read_text(run_dir + "/iiwa-sim.log");
  assert_true(sim_log.find("iiwa-sim: t = 10.000 s") != std::string::npos);
}

void lockstep_iiwa_6dof_obstacle(void**) { expect_lockstep_run("iiwa_6dof_obstacle.yaml"); }

void lockstep_iiwa_cartesian(void**) { expect_lockstep_run("iiwa_cartesian.yaml"); }

// Also through --isolated: a namespace of its own inside the test's.
void lockstep_iiwa_joint_space(void**) {
  expect_lockstep_run("iiwa_joint_space.yaml", {"--isolated"});
}

void lockstep_iiwa_obstacle_3d(void**) { expect_lockstep_run("iiwa_obstacle_3d.yaml"); }

void lockstep_iiwa_elbow_obstacle(void**) { expect_lockstep_run("iiwa_elbow_obstacle.yaml"); }

void lockstep_iiwa_link_in_the_way(void**) { expect_lockstep_run("iiwa_link_in_the_way.yaml"); }

// The rhythmic task with the real processes: 10 cycles round the still bottle, 0 contacts,
// done at the anchor (issue 19). 34 s of simulated time: 29 s of wall time on an idle machine,
// more than the 60 s lockstep default of tools/launch on a loaded one, so 150 s.
void lockstep_iiwa_wiping(void**) { expect_lockstep_run("iiwa_wiping.yaml", {}, 150.0); }
// A model file (dmp-learn's) loaded without learning runs to done like a learned demonstration.
void lockstep_iiwa_taught_reach(void**) { expect_lockstep_run("iiwa_taught_reach.yaml"); }

void realtime_iiwa_6dof_obstacle(void**) {
  const LaunchResult run = launch_run(repo_path("config/iiwa_6dof_obstacle.yaml"), {});
  expect_goal_reached(run, experiment("iiwa_6dof_obstacle.yaml"));
  // In real time the planner's clock ticks: the statistics are measured, not zero.
  assert_true(run.summary.number("tick_compute_max_us") > 0.0);
  assert_true(run.summary.number("duration_s") > 10.0);
}

void every_iiwa_config_has_a_case(void**) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(repo_path("config"))) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("iiwa_", 0) != 0 || entry.path().extension() != ".yaml") continue;
    experiment(name);
    ++count;
  }
  assert_int_equal(count, sizeof(kExperiments) / sizeof(kExperiments[0]));
}

void launch_bad_command_line_exits_2(void**) {
  const std::string config = repo_path("config/iiwa_6dof.yaml");
  const std::vector<std::vector<std::string>> bad = {
      {},
      {config, "--bogus"},
      {config, "--timeout"},
      {config, "--timeout", "-3"},
      {"/nonexistent.yaml"},
      {config, "--sim-config", "/nonexistent.yaml"},
      {config, config},
  };
  for (const std::vector<std::string>& args : bad) {
    dmpfield::test::Script script(repo_path("tools/launch"), args);
    assert_int_equal(script.wait(30.0), 2);
  }
}

void monitor_bad_command_line_exits_2(void**) {
  const std::string monitor = dmpfield::test::bin_path("dmp-monitor");
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{"--bogus"}, {"--timeout", "0"}, {"--timeout"}}) {
    dmpfield::test::Script script(monitor, args);
    assert_int_equal(script.wait(30.0), 2);
  }
}

// Without a planner the monitor gives up after --timeout and reports it.
void monitor_times_out_without_planner(void**) {
  dmpfield::test::Script script(dmpfield::test::bin_path("dmp-monitor"),
                                {"--timeout", "0.3", "--quiet"});
  assert_int_equal(script.wait(30.0), 1);
  const std::string output = script.output();
  const FlatJson summary(dmpfield::test::last_line(output));
  assert_string_equal(summary.text("state").c_str(), "timeout");
  assert_true(summary.is_null("goal_position_error_m"));
  assert_int_equal(static_cast<long long>(summary.number("statuses")), 0);
  assert_int_equal(output.find('\n'), output.size() - 1);  // --quiet: the JSON line only
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(lockstep_iiwa_6dof),
    cmocka_unit_test(lockstep_iiwa_6dof_obstacle),
    cmocka_unit_test(lockstep_iiwa_cartesian),
    cmocka_unit_test(lockstep_iiwa_joint_space),
    cmocka_unit_test(lockstep_iiwa_obstacle_3d),
    cmocka_unit_test(lockstep_iiwa_elbow_obstacle),
    cmocka_unit_test(lockstep_iiwa_link_in_the_way),
    cmocka_unit_test(lockstep_iiwa_wiping),
    cmocka_unit_test(lockstep_iiwa_taught_reach),
    cmocka_unit_test(realtime_iiwa_6dof_obstacle),
    cmocka_unit_test(every_iiwa_config_has_a_case),
    cmocka_unit_test(launch_bad_command_line_exits_2),
    cmocka_unit_test(monitor_bad_command_line_exits_2),
    cmocka_unit_test(monitor_times_out_without_planner))
// clang-format on
