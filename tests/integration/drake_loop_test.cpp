// SPDX-License-Identifier: BSD-3-Clause
// dmp-planner speaking Drake's iiwa protocol, with real processes over LCM multicast in a private
// network namespace (ctest runs the binary under tools/netns-run):
// - against Drake's own simulation (tools/drake-sim: pydrake's SimIiwaDriver, IiwaCommandReceiver,
//   IiwaStatusSender) it runs iiwa_6dof.yaml and iiwa_6dof_obstacle.yaml to done; the test decodes
//   every drake.lcmt_iiwa_status and lcmt_iiwa_command on the bus and checks, from Drake's
//   measured joint positions through the project's forward kinematics, the goal errors and the
//   flange's clearance to the sphere, the joint limits, and that no command moved more than one
//   status period of the velocity limits nor came within 1 degree of a joint limit;
// - against iiwa-sim --protocol drake the same, and next to it the project's own protocol on the
//   same experiment: what the 200 Hz status costs in tracking error (printed);
// - tools/launch --protocol drake runs both pairings to done.
// The bus side (both systems on one bus, the other protocol's status rejected):
// drake_bus_test.cpp. The measured numbers are printed (no timing is asserted).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "integration/drake_recorder.hpp"
#include "integration/integration_support.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::planner_state_t;
using dmpfield::test::kRunTimeout;
using dmpfield::test::Record;
using dmpfield::test::Recorder;
using dmpfield::test::repo_path;
using dmpfield::test::Script;
using dmpfield::test::Sim;
using dmpfield::test::start_planner;
using dmpfield::test::start_sim;

constexpr double kMargin = M_PI / 180.0;  // rad, the driver's margin

void print(const char* what, const Record& r) {
  const planner_state_t& s = r.last_state;
  std::fprintf(stderr,
               "%s: state %d, goal error %.2e m %.2e rad, tracking (desired for the next status vs "
               "measured there) max %.2e "
               "m rms %.2e m, statuses %lld, commands %lld, min flange clearance (FK of the "
               "measured q) %.4f m, min joint-limit margin %.4f rad, max command step %.3f of "
               "v_max T, min command margin %.4f rad\n",
               what, s.state, s.goal_position_error, s.goal_orientation_error, r.max_tracking,
               r.rms_tracking, r.statuses, r.commands, r.min_flange_clearance, r.min_limit_margin,
               r.max_command_step_ratio, r.min_command_margin);
}

// One drake-protocol run of config against sim; asserts what every such run must show.
Record drake_run(Sim sim, const std::string& config, bool sphere) {
  Recorder recorder("IIWA_STATUS", "IIWA_COMMAND", true, sphere);
  Script simulator = start_sim(sim, config, "drake", "IIWA_STATUS", "IIWA_COMMAND");
  Script planner = start_planner(config, "drake", "IIWA_STATUS", "IIWA_COMMAND");
  const bool ended = recorder.wait_end(kRunTimeout);
  const Record r = recorder.record();
  print((config + (sim == Sim::kDrake ? " against tools/drake-sim" : " against iiwa-sim drake"))
            .c_str(),
        r);
  if (!ended) {
    std::fprintf(stderr, "the run did not end within %g s\nplanner:\n%s\nsimulator:\n%s\n",
                 kRunTimeout, planner.output().c_str(), simulator.output().c_str());
  }
  assert_true(ended);
  if (sim == Sim::kOde) {
    // One command per status, as the simulator counts it (stopped first, so that the planner's
    // stop does not leave a status unanswered): at most the first status unanswered (published
    // before the planner subscribed), no command ignored as stale.
    assert_int_equal(simulator.stop(), 0);
    long long unanswered = -1;
    long long ignored = -1;
    const std::string out = simulator.output();
    const std::size_t at = out.find("; lockstep: ");
    assert_true(at != std::string::npos);
    assert_int_equal(
        std::sscanf(out.c_str() + at, "; lockstep: %lld statuses unanswered, %lld commands ignored",
                    &unanswered, &ignored),
        2);
    std::fprintf(stderr, "iiwa-sim: %lld statuses unanswered, %lld commands ignored\n", unanswered,
                 ignored);
    assert_true(unanswered >= 0 && unanswered <= 1);
    assert_int_equal(ignored, 0);
  }
  assert_int_equal(r.last_state.state, planner_state_t::DONE);
  ASSERT_BELOW(r.last_state.goal_position_error, 2e-3);
  ASSERT_BELOW(r.last_state.goal_orientation_error, 1e-2);
  assert_int_equal(r.last_state.messages_rejected, 0);
  assert_true(r.statuses > 1000);
  assert_true(r.commands > 1000);
  // Each command with the utime of a status (the count per status is the simulator's, above).
  assert_int_equal(r.commands_off_utime, 0);
  ASSERT_BELOW(r.max_command_step_ratio, 1.0 + 1e-9);
  assert_true(r.min_command_margin >= kMargin - 1e-9);
  assert_true(r.min_limit_margin > 0.0);
  return r;
}

void drake_sim_runs_6dof(void**) { drake_run(Sim::kDrake, "iiwa_6dof.yaml", false); }

void drake_sim_runs_6dof_obstacle(void**) {
  const Record r = drake_run(Sim::kDrake, "iiwa_6dof_obstacle.yaml", true);
  assert_true(r.min_flange_clearance > 0.0);
}

// The project's own protocol on the same experiment, for the comparison.
Record dmpfield_run(const std::string& config) {
  Recorder recorder("IIWA_STATUS", "IIWA_COMMAND", false, true);
  Script simulator = start_sim(Sim::kOde, config, "dmpfield", "IIWA_STATUS", "IIWA_COMMAND");
  Script planner = start_planner(config, "dmpfield", "IIWA_STATUS", "IIWA_COMMAND");
  assert_true(recorder.wait_end(kRunTimeout));
  const Record r = recorder.record();
  print((config + " with the dmpfield protocol (1 kHz velocity commands)").c_str(), r);
  assert_int_equal(r.last_state.state, planner_state_t::DONE);
  return r;
}

void ode_sim_drake_protocol_and_its_tracking_cost(void**) {
  const Record drake = drake_run(Sim::kOde, "iiwa_6dof_obstacle.yaml", true);
  assert_true(drake.min_flange_clearance > 0.0);
  const Record own = dmpfield_run("iiwa_6dof_obstacle.yaml");
  std::fprintf(stderr,
               "tracking cost of the 200 Hz position protocol on iiwa-sim: max %.2e m (1 kHz "
               "velocity: %.2e m), rms %.2e m (%.2e m)\n",
               drake.max_tracking, own.max_tracking, drake.rms_tracking, own.rms_tracking);
  assert_true(own.min_flange_clearance > 0.0);
}

// tools/launch CONFIG --protocol drake [--sim drake|ode] runs either pairing to done; the monitor
// reads Drake's status (its summary's joint-limit margin and velocity ratio come from it).
void launch_runs_both_drake_pairings(void**) {
  for (const char* sim : {"drake", "ode"}) {
    const dmpfield::test::LaunchResult run =
        dmpfield::test::launch(repo_path("config/iiwa_6dof_obstacle.yaml"),
                               {"--lockstep", "--protocol", "drake", "--sim", sim});
    const dmpfield::test::FlatJson& s = run.summary;
    std::fprintf(stderr, "launch --protocol drake --sim %s: goal %.2e m %.2e rad\n", sim,
                 s.number("goal_position_error_m"), s.number("goal_orientation_error_rad"));
    assert_int_equal(run.exit_code, 0);
    assert_string_equal(s.text("state").c_str(), "done");
    ASSERT_BELOW(s.number("goal_position_error_m"), 2e-3);
    assert_true(s.number("min_limit_margin_rad") > 0.0);
    ASSERT_BELOW(s.number("max_velocity_ratio"), 1.0);
    assert_true(s.number("statuses") > 1000);
    assert_int_equal(static_cast<long long>(s.number("monitor_rejected")), 0);
  }
  // --sim drake needs --protocol drake.
  Script refused(repo_path("tools/launch"), {repo_path("config/iiwa_6dof.yaml"), "--sim", "drake"});
  assert_int_equal(refused.wait(30.0), 2);
}

// From Drake's protocol (docs/teaching.md): a log of drake.lcmt_iiwa_status recorded from
// tools/drake-sim (tools/launch --log) learns with `dmp-learn --protocol drake` into a model file
// that dmp-planner --protocol drake runs to done, against both simulations.
void a_drake_sim_log_learns_into_a_model_that_runs(void**) {
  const std::string log = dmpfield::test::temp_dir() + "/taught.lcm";
  const dmpfield::test::LaunchResult taught =
      dmpfield::test::launch(repo_path("config/iiwa_6dof.yaml"),
                             {"--lockstep", "--protocol", "drake", "--sim", "drake", "--log", log});
  assert_int_equal(taught.exit_code, 0);
  const std::string model = dmpfield::test::temp_dir() + "/taught.json";
  Script learn(dmpfield::test::bin_path("dmp-learn"), {log, "--protocol", "drake", "--out", model});
  assert_int_equal(learn.wait(kRunTimeout), 0);
  std::fprintf(stderr, "dmp-learn: %s", learn.output().c_str());
  // iiwa_6dof.yaml's start configuration: the approach moves there, the model starts near it.
  const std::string config = dmpfield::test::write_temp(
      "taught.yaml", "dmp: {model: " + model +
                         "}\nplanner:\n  mode: pose\n  start_configuration: [-1.379052, "
                         "-0.184313, 0.617667, -1.653402, -1.535101, -0.764581, 1.168875]\n");
  for (const char* sim : {"drake", "ode"}) {
    const dmpfield::test::LaunchResult run =
        dmpfield::test::launch(config, {"--lockstep", "--protocol", "drake", "--sim", sim});
    const dmpfield::test::FlatJson& s = run.summary;
    std::fprintf(stderr, "taught model, --protocol drake --sim %s: %s, goal %.2e m %.2e rad\n", sim,
                 s.text("state").c_str(), s.number("goal_position_error_m"),
                 s.number("goal_orientation_error_rad"));
    assert_int_equal(run.exit_code, 0);
    assert_string_equal(s.text("state").c_str(), "done");
    ASSERT_BELOW(s.number("goal_position_error_m"), 2e-3);
    assert_int_equal(static_cast<long long>(s.number("contacts")), 0);
  }
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN_WITH(
    drake_bus_cases,
    cmocka_unit_test(drake_sim_runs_6dof),
    cmocka_unit_test(drake_sim_runs_6dof_obstacle),
    cmocka_unit_test(ode_sim_drake_protocol_and_its_tracking_cost),
    cmocka_unit_test(launch_runs_both_drake_pairings),
    cmocka_unit_test(a_drake_sim_log_learns_into_a_model_that_runs))
// clang-format on
