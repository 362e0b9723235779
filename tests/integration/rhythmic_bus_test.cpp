// SPDX-License-Identifier: BSD-3-Clause
// The rhythmic task driven over the bus with the real processes (tools/launch --lockstep:
// dmp-planner, iiwa-sim, dmp-monitor, dmp-logger; goal-send) in a private network namespace:
// config/iiwa_wiping.yaml with planner.cycles 0 (until stopped) gets `goal-send --amplitude 0.6`
// 5 s into the DMP and `goal-send --stop` 10 s in (PLANNER_GOAL's AMPLITUDE and STOP commands).
// The run ends done, at rest at the anchor, without contact; and the amplitude change makes no
// step in the command: in the 2.5 s (one period) after it, the largest change of the commanded
// joint velocities from one tick to the next stays below twice the largest of the period before
// it (the undisturbed wiping).
// config/iiwa_wiping.yaml as it is (10 cycles round a still bottle that bends every cycle's
// path): done at rest at the anchor without contact, and every cycle from the second on repeats
// the one before within 1 mm at the measured flange (max |y(t) - y(t - period)| over t >= 2
// periods; the first cycle is the amplitude's rise from rest).
// And config/iiwa_wiping_crossing.yaml (10 cycles while a sphere crosses the wiping area): once
// the sphere no longer acts (no coupling, no safety override, no active link distance) for a
// whole period, every further cycle repeats the one before within 1 mm.
#include <lcm/eventlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dmpfield/iiwa_command_t.hpp"
#include "dmpfield/planner_state_t.hpp"
#include "integration/integration_support.hpp"
#include "lcm_test_support.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::test::ChildProcess;
using dmpfield::test::FlatJson;
using dmpfield::test::LaunchResult;
using dmpfield::test::LcmTestBus;
using dmpfield::test::repo_path;

constexpr double kPeriod = 2.5;       // s, dmp.period of iiwa_wiping.yaml and _crossing.yaml
constexpr double kAmplitudeAt = 5.0;  // s of DMP time
constexpr double kStopAt = 10.0;

// config/iiwa_wiping.yaml running until stopped (planner.cycles 0), the URDF by absolute path.
std::string wiping_until_stopped() {
  std::string text = dmpfield::test::read_text(repo_path("config/iiwa_wiping.yaml"));
  const std::string cycles = "  cycles: 10\n";
  const std::size_t at = text.find(cycles);
  assert_true(at != std::string::npos);
  text.replace(at, cycles.size(), "  cycles: 0\n");
  if (text.back() != '\n') text += '\n';
  text += "  urdf: " + repo_path("config/robots/iiwa14.urdf") + "\n";
  return dmpfield::test::write_temp("wiping_until_stopped.yaml", text);
}

struct Tick {
  double time;    // s, the DMP time of the latest PLANNER_STATE
  double change;  // rad/s, the largest joint's command change from the command before
};

// The log's commands with the DMP time, and the DMP times of the PLANNER_GOAL messages.
void read_log(const std::string& path, std::vector<Tick>& ticks, std::vector<double>& goals) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  assert_non_null(log);
  double time = 0.0;
  std::vector<double> last;
  while (lcm_eventlog_event_t* event = lcm_eventlog_read_next_event(log)) {
    const std::string channel(event->channel, static_cast<std::size_t>(event->channellen));
    const int size = static_cast<int>(event->datalen);
    if (channel == "PLANNER_STATE") {
      dmpfield::planner_state_t state;
      if (state.decode(event->data, 0, size) == size) time = state.time;
    } else if (channel == "PLANNER_GOAL") {
      goals.push_back(time);
    } else if (channel == "IIWA_COMMAND") {
      dmpfield::iiwa_command_t command;
      if (command.decode(event->data, 0, size) == size) {
        if (last.size() == command.joint_velocity.size()) {
          double change = 0.0;
          for (std::size_t j = 0; j < last.size(); ++j) {
            change = std::max(change, std::fabs(command.joint_velocity[j] - last[j]));
          }
          ticks.push_back({time, change});
        }
        last = command.joint_velocity;
      }
    }
    lcm_eventlog_free_event(event);
  }
  lcm_eventlog_destroy(log);
}

double largest_change(const std::vector<Tick>& ticks, double from, double to) {
  double largest = 0.0;
  for (const Tick& t : ticks) {
    if (t.time >= from && t.time < to) largest = std::max(largest, t.change);
  }
  return largest;
}

// The running ticks of a log's PLANNER_STATE: DMP time, measured flange position, and whether the
// obstacle acted in the tick (coupling, the links' safety override or an active link distance).
struct Sample {
  double time;
  Eigen::Vector3d y;
  bool acted;
};

// Calls visit(state) for every PLANNER_STATE message of the log at `path` that decodes.
template <class Visit>
void for_each_planner_state(const std::string& path, Visit visit) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  assert_non_null(log);
  while (lcm_eventlog_event_t* event = lcm_eventlog_read_next_event(log)) {
    const std::string channel(event->channel, static_cast<std::size_t>(event->channellen));
    dmpfield::planner_state_t state;
    if (channel == "PLANNER_STATE" &&
        state.decode(event->data, 0, static_cast<int>(event->datalen)) ==
            static_cast<int>(event->datalen)) {
      visit(state);
    }
    lcm_eventlog_free_event(event);
  }
  lcm_eventlog_destroy(log);
}

std::vector<Sample> running_samples(const std::string& path) {
  std::vector<Sample> samples;
  for_each_planner_state(path, [&](const dmpfield::planner_state_t& state) {
    if (state.state != dmpfield::planner_state_t::RUNNING) return;
    const bool coupled =
        state.coupling[0] != 0.0 || state.coupling[1] != 0.0 || state.coupling[2] != 0.0;
    samples.push_back({state.time,
                       Eigen::Vector3d(state.measured_position[0], state.measured_position[1],
                                       state.measured_position[2]),
                       coupled || state.safety_override != 0 || state.arm_constraints > 0});
  });
  return samples;
}

// y at time t, linear between the samples around it (t within the samples).
Eigen::Vector3d position_at(const std::vector<Sample>& samples, double t) {
  const auto after = std::lower_bound(samples.begin(), samples.end(), t,
                                      [](const Sample& s, double time) { return s.time < time; });
  if (after == samples.begin()) return after->y;
  if (after == samples.end()) return samples.back().y;
  const Sample& a = *(after - 1);
  const double u = (t - a.time) / (after->time - a.time);
  return (1.0 - u) * a.y + u * after->y;
}

// m, max |y(t) - y(t - period)| over the samples of cycle k + 1 (DMP time in [k P, (k + 1) P)).
double cycle_deviation(const std::vector<Sample>& samples, int k) {
  double deviation = 0.0;
  for (const Sample& s : samples) {
    if (s.time >= k * kPeriod && s.time < (k + 1) * kPeriod) {
      deviation = std::max(deviation, (s.y - position_at(samples, s.time - kPeriod)).norm());
    }
  }
  return deviation;
}

// Whether the obstacle acted in cycle k + 1.
bool acted_in(const std::vector<Sample>& samples, int k) {
  for (const Sample& s : samples) {
    if (s.acted && s.time >= k * kPeriod && s.time < (k + 1) * kPeriod) return true;
  }
  return false;
}

// The measured flange positions of the log's PLANNER_STATE messages in state DONE.
std::vector<Eigen::Vector3d> done_positions(const std::string& path) {
  std::vector<Eigen::Vector3d> positions;
  for_each_planner_state(path, [&](const dmpfield::planner_state_t& state) {
    if (state.state != dmpfield::planner_state_t::DONE) return;
    positions.emplace_back(state.measured_position[0], state.measured_position[1],
                           state.measured_position[2]);
  });
  return positions;
}

void round_the_bottle_every_cycle_repeats_within_1_mm(void**) {
  constexpr int kCycles = 10;  // iiwa_wiping.yaml's planner.cycles
  const std::string log = dmpfield::test::temp_dir() + "/wiping_bottle.lcm";
  const LaunchResult result = dmpfield::test::launch(
      repo_path("config/iiwa_wiping.yaml"),
      {"--lockstep", "--log", log, "--timeout", std::to_string(dmpfield::test::scaled(150.0))});
  const FlatJson& s = result.summary;
  assert_int_equal(result.exit_code, 0);
  assert_string_equal(s.text("state").c_str(), "done");
  assert_int_equal(static_cast<long long>(s.number("contacts")), 0);
  assert_true(s.number("min_clearance_m") > 0.0);
  assert_true(s.number("min_arm_clearance_m") > 0.0);
  ASSERT_BELOW(s.number("goal_position_error_m"), 1e-3);  // at the anchor
  const std::vector<Sample> samples = running_samples(log);
  assert_true(samples.size() > 1000);
  assert_true(samples.back().time >= kCycles * kPeriod);  // the 10 cycles ran before the stop
  std::fprintf(stderr, "cycle  2 vs 1 (the rise): max |y(t) - y(t - period)| = %.3g m\n",
               cycle_deviation(samples, 1));
  for (int k = 2; k < kCycles; ++k) {  // cycle k + 1 against cycle k
    const double deviation = cycle_deviation(samples, k);
    std::fprintf(stderr, "cycle %2d vs %d: max |y(t) - y(t - period)| = %.3g m%s\n", k + 1, k,
                 deviation, acted_in(samples, k) ? " (the bottle acted)" : "");
    assert_true(acted_in(samples, k));  // the bottle bends every cycle
    ASSERT_BELOW(deviation, 1e-3);
  }
  // At rest once done: the flange moves less than 0.1 mm over the DONE states the log holds.
  const std::vector<Eigen::Vector3d> done = done_positions(log);
  assert_true(done.size() >= 2);
  double spread = 0.0;
  for (const Eigen::Vector3d& p : done) spread = std::max(spread, (p - done.front()).norm());
  std::fprintf(stderr,
               "done at DMP time %.3f s, %.3g m from the anchor; %zu done states within "
               "%.3g m\n",
               s.number("dmp_time_s"), s.number("goal_position_error_m"), done.size(), spread);
  ASSERT_BELOW(spread, 1e-4);
}

void after_the_crossing_the_cycles_repeat_within_1_mm(void**) {
  constexpr int kCycles = 10;  // iiwa_wiping_crossing.yaml's planner.cycles
  const std::string log = dmpfield::test::temp_dir() + "/wiping.lcm";
  const LaunchResult result = dmpfield::test::launch(
      repo_path("config/iiwa_wiping_crossing.yaml"),
      {"--lockstep", "--log", log, "--timeout", std::to_string(dmpfield::test::scaled(150.0))});
  assert_int_equal(result.exit_code, 0);
  assert_string_equal(result.summary.text("state").c_str(), "done");
  assert_int_equal(static_cast<long long>(result.summary.number("contacts")), 0);
  const std::vector<Sample> samples = running_samples(log);
  assert_true(samples.size() > 1000);
  double last_acted = -1.0;
  for (const Sample& s : samples) {
    if (s.acted) last_acted = s.time;
  }
  // The sphere crosses: it acts on the motion after the second cycle.
  assert_true(last_acted > 2.0 * kPeriod);
  int checked = 0;
  double crossing = 0.0;
  for (int k = 1; k < kCycles; ++k) {  // cycle k + 1 against cycle k
    const double deviation = cycle_deviation(samples, k);
    const bool after = k * kPeriod >= last_acted + kPeriod;  // both cycles free of the sphere
    std::fprintf(stderr, "cycle %2d: max |y(t) - y(t - period)| = %.3g m%s\n", k + 1, deviation,
                 after ? " (after the crossing)" : "");
    if (after) {
      ASSERT_BELOW(deviation, 1e-3);
      ++checked;
    } else if (k >= 2) {
      crossing = std::max(crossing, deviation);
    }
  }
  std::fprintf(stderr, "the sphere last acted at DMP time %.3f s; %d cycles after it checked\n",
               last_acted, checked);
  assert_true(checked >= 2);
  assert_true(crossing > 0.01);  // the crossing does change the cycles
}

void the_bus_changes_the_amplitude_and_stops_at_the_anchor(void**) {
  const std::string log = dmpfield::test::temp_dir() + "/wiping_stopped.lcm";
  const std::string config = wiping_until_stopped();
  LcmTestBus bus;
  dmpfield::test::Script run = dmpfield::test::start_launch(
      config,
      {"--lockstep", "--log", log, "--timeout", std::to_string(dmpfield::test::scaled(150.0))});
  bus.wait_running(kAmplitudeAt, 120.0);
  ChildProcess amplitude("goal-send", {"--amplitude", "0.6"}, false);
  assert_int_equal(amplitude.wait(20.0), 0);
  bus.wait_running(kStopAt, 120.0);
  ChildProcess stop("goal-send", {"--stop"}, false);
  assert_int_equal(stop.wait(20.0), 0);
  const LaunchResult result = dmpfield::test::finish_launch(run, dmpfield::test::scaled(170.0));
  const FlatJson& s = result.summary;
  assert_int_equal(result.exit_code, 0);
  assert_string_equal(s.text("state").c_str(), "done");
  assert_int_equal(static_cast<long long>(s.number("contacts")), 0);
  ASSERT_BELOW(s.number("goal_position_error_m"), 5e-3);          // at the anchor
  ASSERT_BELOW(s.number("dmp_time_s"), kStopAt + 4.0 * kPeriod);  // the stop ended it
  assert_int_equal(static_cast<long long>(s.number("messages_rejected")), 0);

  std::vector<Tick> ticks;
  std::vector<double> goals;
  read_log(log, ticks, goals);
  assert_int_equal(goals.size(), 2);  // the amplitude, then the stop
  const double at = goals[0];
  const double before = largest_change(ticks, at - kPeriod, at);
  const double after = largest_change(ticks, at, at + kPeriod);
  std::fprintf(stderr,
               "amplitude at DMP time %.3f s, stop at %.3f s; largest command change per tick: "
               "%.4g rad/s in the period before, %.4g rad/s in the period after; done at %.3f s, "
               "%.3g m from the anchor\n",
               at, goals[1], before, after, s.number("dmp_time_s"),
               s.number("goal_position_error_m"));
  assert_true(at >= kAmplitudeAt && at < kStopAt);
  assert_true(before > 0.0);
  ASSERT_BELOW(after, 2.0 * before);
}

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(round_the_bottle_every_cycle_repeats_within_1_mm),
                   cmocka_unit_test(the_bus_changes_the_amplitude_and_stops_at_the_anchor),
                   cmocka_unit_test(after_the_crossing_the_cycles_repeat_within_1_mm))
