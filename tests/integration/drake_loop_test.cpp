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
// - both systems on one bus, on their own channels, do not feed each other; a planner on the
//   other protocol's channel rejects every status, names its type (by fingerprint) in a
//   rate-limited log line and never commands.
// The measured numbers are printed (no timing is asserted).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "dmpfield/iiwa_status_t.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"
#include "dmpfield/planner_state_t.hpp"
#include "drake/lcmt_iiwa_command.hpp"
#include "drake/lcmt_iiwa_status.hpp"
#include "integration/integration_support.hpp"
#include "nodes/process.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::planner_state_t;
using dmpfield::test::ChildProcess;
using dmpfield::test::repo_path;
using dmpfield::test::Script;

constexpr int kJoints = 7;
constexpr double kStatusPeriod = 0.005;   // s
constexpr double kMargin = M_PI / 180.0;  // rad, the driver's margin
constexpr double kRunTimeout = 150.0;     // s of wall time for one run
// The sphere of config/iiwa_6dof_obstacle.yaml (m, world).
const Eigen::Vector3d kSphere(-0.006, 0.234, 0.94);
constexpr double kSphereRadius = 0.05;

// What one run looked like on the bus.
struct Record {
  long long statuses = 0;
  long long commands = 0;
  long long commands_off_utime = 0;        // commands whose utime is no status's utime
  double min_flange_clearance = INFINITY;  // m, from the measured q (FK)
  double min_limit_margin = INFINITY;      // rad, measured q to the joint limits
  double max_command_step_ratio = 0.0;     // max |q_cmd - previous q_cmd| / (v_max T)
  double min_command_margin = INFINITY;    // rad, commanded q to the joint limits
  // Tracking: the flange position the planner wanted for the next status (PLANNER_STATE's
  // desired_position after its ticks for one status) against the one measured at that status
  // (FK of its joint positions), while running. m.
  double max_tracking = 0.0;
  double rms_tracking = NAN;
  planner_state_t last_state{};
  bool ended = false;  // DONE or FAULT seen
};

// Listens to one system's status, command and PLANNER_STATE channels.
class Recorder {
 public:
  // drake: the status and commands are Drake's (else the project's status, commands ignored);
  // sphere: measure the flange's clearance to config/iiwa_6dof_obstacle.yaml's sphere.
  Recorder(const std::string& status_channel, const std::string& command_channel, bool drake,
           bool sphere)
      : chain_(dmpfield::SerialChain::from_urdf_file(repo_path("config/robots/iiwa14.urdf"),
                                                     "iiwa_link_0", "iiwa_link_ee")),
        data_(chain_),
        sphere_(sphere) {
    assert_true(lcm_.good());
    if (drake) {
      lcm_.subscribe(status_channel, &Recorder::on_status, this);
      lcm_.subscribe(command_channel, &Recorder::on_command, this);
    } else {
      lcm_.subscribe(status_channel, &Recorder::on_own_status, this);
    }
    lcm_.subscribe("PLANNER_STATE", &Recorder::on_state, this);
  }

  bool wait_until(const std::function<bool()>& done, double timeout_s) {
    const double deadline = dmpfield::test::wall_seconds() + timeout_s;
    while (!done()) {
      if (dmpfield::test::wall_seconds() > deadline) return false;
      lcm_.handleTimeout(10);
    }
    return true;
  }

  bool wait_end(double timeout_s) {
    return wait_until([this] { return record_.ended; }, timeout_s);
  }

  // The record, with the tracking error computed.
  Record record() const {
    Record r = record_;
    // Checked at the end: two senders' datagrams may reach a third out of order on loopback.
    for (const std::int64_t utime : command_utimes_) {
      if (flange_.count(utime) == 0) ++r.commands_off_utime;
    }
    double sum2 = 0.0;
    long long count = 0;
    for (const auto& [utime, desired] : desired_) {
      const auto next = flange_.upper_bound(utime);
      if (next == flange_.end()) continue;
      const double e = (desired - next->second).norm();
      r.max_tracking = std::max(r.max_tracking, e);
      sum2 += e * e;
      ++count;
    }
    if (count > 0) r.rms_tracking = std::sqrt(sum2 / static_cast<double>(count));
    return r;
  }

 private:
  void on_status(const lcm::ReceiveBuffer*, const std::string&,
                 const ::drake::lcmt_iiwa_status* status) {
    assert_int_equal(status->num_joints, kJoints);
    measured(status->utime, status->joint_position_measured);
  }

  void on_own_status(const lcm::ReceiveBuffer*, const std::string&,
                     const dmpfield::iiwa_status_t* status) {
    measured(status->utime, status->joint_position_measured);
  }

  void measured(std::int64_t utime, const std::vector<double>& position) {
    if (record_.ended) return;
    ++record_.statuses;
    Eigen::VectorXd q(kJoints);
    for (int j = 0; j < kJoints; ++j) q[j] = position[j];
    for (int j = 0; j < kJoints; ++j) {
      record_.min_limit_margin =
          std::min({record_.min_limit_margin, q[j] - chain_.lower_limits()[j],
                    chain_.upper_limits()[j] - q[j]});
    }
    dmpfield::forward_kinematics(chain_, data_, q);
    const Eigen::Vector3d flange =
        dmpfield::frame_pose(data_, chain_.num_frames() - 1).translation();
    flange_[utime] = flange;
    if (sphere_) {
      record_.min_flange_clearance =
          std::min(record_.min_flange_clearance, (flange - kSphere).norm() - kSphereRadius);
    }
  }

  void on_command(const lcm::ReceiveBuffer*, const std::string&,
                  const ::drake::lcmt_iiwa_command* command) {
    if (record_.ended) return;
    assert_int_equal(command->num_joints, kJoints);
    assert_int_equal(command->num_torques, 0);
    ++record_.commands;
    command_utimes_.push_back(command->utime);
    for (int j = 0; j < kJoints; ++j) {
      const double q = command->joint_position[j];
      assert_true(std::isfinite(q));
      record_.min_command_margin = std::min(
          {record_.min_command_margin, q - chain_.lower_limits()[j], chain_.upper_limits()[j] - q});
      if (!last_command_.empty()) {
        record_.max_command_step_ratio = std::max(
            record_.max_command_step_ratio,
            std::fabs(q - last_command_[j]) / (chain_.velocity_limits()[j] * kStatusPeriod));
      }
    }
    last_command_ = command->joint_position;
  }

  void on_state(const lcm::ReceiveBuffer*, const std::string&, const planner_state_t* state) {
    if (record_.ended) return;
    record_.last_state = *state;
    if (state->state == planner_state_t::RUNNING) {
      desired_[state->utime] = Eigen::Vector3d(
          state->desired_position[0], state->desired_position[1], state->desired_position[2]);
    }
    if (state->state == planner_state_t::DONE || state->state == planner_state_t::FAULT) {
      record_.ended = true;
    }
  }

  lcm::LCM lcm_;
  dmpfield::SerialChain chain_;
  dmpfield::ChainData data_;
  std::vector<std::int64_t> command_utimes_;
  std::vector<double> last_command_;
  const bool sphere_;
  std::map<std::int64_t, Eigen::Vector3d> flange_;   // status utime: measured flange position
  std::map<std::int64_t, Eigen::Vector3d> desired_;  // answered status utime: desired position
  Record record_;
};

enum class Sim { kDrake, kOde };

std::vector<std::string> channel_args(const std::string& status, const std::string& command) {
  return {"--status-channel", status, "--command-channel", command};
}

// tools/drake-sim or iiwa-sim (with the experiment's obstacles) in lockstep, on the channels.
Script start_sim(Sim sim, const std::string& config, const std::string& protocol,
                 const std::string& status, const std::string& command) {
  std::vector<std::string> args = {"--lockstep"};
  if (sim == Sim::kDrake) args.insert(args.end(), {"--lockstep-timeout", "5"});
  const std::vector<std::string> channels = channel_args(status, command);
  args.insert(args.end(), channels.begin(), channels.end());
  if (sim == Sim::kDrake) return Script(repo_path("tools/drake-sim"), args);
  args.insert(args.end(), {"--protocol", protocol, "--obstacles", repo_path("config/" + config)});
  return Script(dmpfield::test::bin_path("iiwa-sim"), args);
}

Script start_planner(const std::string& config, const std::string& protocol,
                     const std::string& status, const std::string& command) {
  std::vector<std::string> args = {"--config", repo_path("config/" + config), "--lockstep",
                                   "--protocol", protocol};
  const std::vector<std::string> channels = channel_args(status, command);
  args.insert(args.end(), channels.begin(), channels.end());
  return Script(dmpfield::test::bin_path("dmp-planner"), args);
}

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
  assert_int_equal(r.last_state.state, planner_state_t::DONE);
  ASSERT_BELOW(r.last_state.goal_position_error, 2e-3);
  ASSERT_BELOW(r.last_state.goal_orientation_error, 1e-2);
  assert_int_equal(r.last_state.messages_rejected, 0);
  assert_true(r.statuses > 1000);
  assert_true(r.commands > 1000);
  // One command per status (lockstep: nothing lost), each with the utime of a status.
  assert_int_equal(r.commands_off_utime, 0);
  assert_true(std::llabs(r.commands - r.statuses) <= 2);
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
  // 1.5 s of the simulator's status (realtime: 1 kHz or 200 Hz).
  listener.wait_until([] { return false; }, 1.5);
  const planner_state_t state = listener.record().last_state;
  assert_int_equal(planner.stop(), 0);
  const std::string log = planner.read_stderr();
  std::fprintf(stderr, "planner (%s) on a %s status channel: %lld rejected, %lld commands\n%s",
               planner_protocol.c_str(), sim_protocol.c_str(),
               static_cast<long long>(state.messages_rejected),
               static_cast<long long>(state.commands_sent), log.c_str());
  assert_true(state.messages_rejected > 100);  // 1.5 s of status at 200 Hz or 1 kHz
  assert_int_equal(state.commands_sent, 0);
  assert_int_equal(state.state, planner_state_t::WAITING);
  assert_true(log.find("it is a " + type + " message (by its fingerprint)") != std::string::npos);
  assert_true(log.find("a process speaking the other protocol") != std::string::npos);
  const long long lines = std::count(log.begin(), log.end(), '\n');
  ASSERT_BELOW(static_cast<double>(lines), 5.0 + state.messages_rejected / 1000.0 + 3.0);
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

void drake_planner_rejects_dmpfield_status(void**) {
  expect_other_protocol_rejected("drake", "dmpfield", "dmpfield.iiwa_status_t");
}

void dmpfield_planner_rejects_drake_status(void**) {
  expect_other_protocol_rejected("dmpfield", "drake", "drake.lcmt_iiwa_status");
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(drake_sim_runs_6dof),
    cmocka_unit_test(drake_sim_runs_6dof_obstacle),
    cmocka_unit_test(ode_sim_drake_protocol_and_its_tracking_cost),
    cmocka_unit_test(protocols_share_a_bus_on_their_own_channels),
    cmocka_unit_test(launch_runs_both_drake_pairings),
    cmocka_unit_test(drake_planner_rejects_dmpfield_status),
    cmocka_unit_test(dmpfield_planner_rejects_drake_status))
// clang-format on
