// SPDX-License-Identifier: BSD-3-Clause
// The planner's rhythmic task (issue 19) in kinematic closed loops (q += q_dot dt) of
// config/iiwa_wiping.yaml: 10 cycles round a still bottle that bends every cycle's path, the
// flange and the links never inside it, every cycle from the second on repeating the one before
// within 1 mm, the stop ending at the anchor at rest, and no step in the command when the
// amplitude, the anchor or a stop change the motion; and config/iiwa_wiping_crossing.yaml: a
// sphere crossing the wiping area, the cycles after it passed repeating.
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/planner/planner.hpp"
#include "iiwa_start.hpp"
#include "test_support.hpp"

using namespace dmpfield;
using dmpfield::test::repo_path;

namespace {

PlannerConfig wiping() { return load_planner_config(repo_path("config/iiwa_wiping.yaml")); }
PlannerConfig crossing() {
  return load_planner_config(repo_path("config/iiwa_wiping_crossing.yaml"));
}

// What a closed loop of the planner measured.
struct Loop {
  std::vector<Eigen::Vector3d> running;  // m, the measured flange per tick from the DMP's start
  std::vector<double> cycles;            // Planner::cycles() at those ticks
  std::vector<bool> disturbed;           // the field or the arm avoidance acted at those ticks
  double max_command_step = 0.0;         // rad/s, max_k |q_dot_k - q_dot_k-1|_inf while running
  std::vector<double> command_steps;     // rad/s, |q_dot_k - q_dot_k-1|_inf at those ticks
  double min_clearance = INFINITY;       // m, flange to the nearest sphere surface
  double min_arm_clearance = INFINITY;   // m, nearest link capsule to it
  double max_orientation_error = 0.0;    // rad, to the held orientation while cycling
  double time_done = -1.0;               // s on the planner's clock
  double end_speed = INFINITY;           // m/s, the flange's at the end
  double cycles_at_done = 0.0;
  bool finite = true;  // every command finite
  PlannerOutput last;
};

// Runs the planner from the sim's start for at most `seconds`, until done (and `after` seconds
// more) or a fault; `hook(planner)` before every tick.
Loop run(Planner& planner, double seconds, double after = 0.0,
         const std::function<void(Planner&)>& hook = {}) {
  Loop loop;
  Eigen::VectorXd q = dmpfield::test::start_q();
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(q.size());
  Eigen::VectorXd previous = dq;
  Eigen::Vector3d p_previous = Eigen::Vector3d::Zero();
  const int ticks = static_cast<int>(seconds / planner.period());
  for (int k = 0; k < ticks; ++k) {
    if (hook) hook(planner);
    const PlannerOutput& out = planner.tick(q, dq);
    loop.finite = loop.finite && out.joint_velocity.allFinite();
    previous = dq;
    dq = out.joint_velocity;
    q += dq * planner.period();
    loop.min_clearance = std::min(loop.min_clearance, out.min_clearance);
    loop.min_arm_clearance = std::min(loop.min_arm_clearance, out.arm_clearance);
    const bool moving = out.state == PlannerState::kRunning || out.state == PlannerState::kDone;
    if (moving) {
      const double step = loop.running.empty() ? 0.0 : (dq - previous).cwiseAbs().maxCoeff();
      loop.max_command_step = std::max(loop.max_command_step, step);
      loop.command_steps.push_back(step);
      loop.running.push_back(out.measured_position);
      loop.cycles.push_back(planner.cycles());
      loop.disturbed.push_back(out.coupling.squaredNorm() > 0.0 || out.arm_constraints > 0);
      if (planner.cycles() < 10.0) {
        loop.max_orientation_error =
            std::max(loop.max_orientation_error, out.goal_orientation_error);
      }
    }
    loop.end_speed = (out.measured_position - p_previous).norm() / planner.period();
    p_previous = out.measured_position;
    loop.last = out;
    if (out.state == PlannerState::kDone && loop.time_done < 0.0) {
      loop.time_done = planner.clock();
      loop.cycles_at_done = planner.cycles();
    }
    if (out.state == PlannerState::kFault) break;
    if (loop.time_done >= 0.0 && planner.clock() > loop.time_done + after) break;
  }
  return loop;
}

// m: max over the ticks of cycle c (1-based, of the DMP's cycles) of |p(t) - p(t - period)|, the
// deviation of cycle c from cycle c - 1 at the same phase.
double cycle_deviation(const Loop& loop, int c, int period_ticks) {
  double deviation = 0.0;
  for (std::size_t k = period_ticks; k < loop.running.size(); ++k) {
    if (loop.cycles[k] >= c - 1 && loop.cycles[k] < c) {
      deviation = std::max(deviation, (loop.running[k] - loop.running[k - period_ticks]).norm());
    }
  }
  return deviation;
}

// Whether the field or the arm avoidance acted in cycle c (1-based).
bool disturbed(const Loop& loop, int c) {
  for (std::size_t k = 0; k < loop.running.size(); ++k) {
    if (loop.cycles[k] >= c - 1 && loop.cycles[k] < c && loop.disturbed[k]) return true;
  }
  return false;
}

// rad/s, the largest command change between ticks from cycle `from` (whole and partial) on.
double max_command_step(const Loop& loop, double from) {
  double largest = 0.0;
  for (std::size_t k = 0; k < loop.running.size(); ++k) {
    if (loop.cycles[k] >= from) largest = std::max(largest, loop.command_steps[k]);
  }
  return largest;
}

int period_ticks(const Planner& planner) {
  return static_cast<int>(std::lround(2.0 * M_PI * planner.tau() / planner.period()));
}

}  // namespace

// The wiping config: 10 cycles round the still bottle, the flange and the links outside it, then
// the stop at the anchor at rest. The bottle bends the path of every cycle (the field acts in
// each), the same way each time: every cycle from the second on repeats the one before within
// 1 mm (t >= 2 periods; the first cycle is the amplitude's rise from rest).
static void wiping_round_the_bottle_repeats_every_cycle(void**) {
  const PlannerConfig config = wiping();
  assert_int_equal(config.planner.cycles, 10);
  assert_true(config.planner.arm_avoidance.enabled);
  assert_int_equal(config.obstacles.size(), 1);
  assert_true(config.obstacles[0].velocity.isZero(0.0));
  Planner planner = make_planner(config);
  const Loop loop = run(planner, 60.0, 1.0);
  if (loop.time_done < 0.0) {
    std::fprintf(stderr, "not done: %s %s\n", to_string(loop.last.state), loop.last.fault);
    fail();
  }
  assert_true(loop.finite);
  ASSERT_BELOW(10.0, loop.cycles_at_done);
  ASSERT_BELOW(0.0, loop.min_clearance);
  ASSERT_BELOW(0.0, loop.min_arm_clearance);
  ASSERT_BELOW(loop.last.goal_position_error, 1e-3);
  ASSERT_BELOW(loop.end_speed, 1e-3);
  ASSERT_BELOW(loop.max_orientation_error, 0.05);
  std::fprintf(stderr,
               "bottle: min clearance flange %.4f m, arm %.4f m; done at %.2f s, %.2f cycles; 1 s "
               "later %.2e m from the anchor at %.2e m/s\n",
               loop.min_clearance, loop.min_arm_clearance, loop.time_done, loop.cycles_at_done,
               loop.last.goal_position_error, loop.end_speed);
  const int T = period_ticks(planner);
  for (int c = 2; c <= 10; ++c) {
    const double d = cycle_deviation(loop, c, T);
    std::fprintf(stderr, "bottle: cycle %d vs %d: %.3g mm%s\n", c, c - 1, 1e3 * d,
                 disturbed(loop, c) ? " (the bottle acted)" : "");
    assert_true(disturbed(loop, c));  // the bottle bends every cycle
    if (c >= 3) ASSERT_BELOW(d, 1e-3);
  }
  // The path is bent: the flange passes the bottle farther from it than the undisturbed circle.
  PlannerConfig free = config;
  free.obstacles.clear();
  Planner undisturbed = make_planner(free);
  const Loop straight = run(undisturbed, 60.0);
  double bent = 0.0;
  for (std::size_t k = 0; k < std::min(loop.running.size(), straight.running.size()); ++k) {
    if (loop.cycles[k] >= 2.0 && loop.cycles[k] < 10.0) {
      bent = std::max(bent, (loop.running[k] - straight.running[k]).norm());
    }
  }
  std::fprintf(stderr, "bottle: largest bend from the free circle in cycles 3-10: %.4f m\n", bent);
  ASSERT_BELOW(0.01, bent);
}

// The crossing config: 10 cycles, the flange and the links outside the crossing sphere, then the
// stop at the anchor at rest; the cycles after the sphere passed repeat to 1 mm.
static void wiping_runs_ten_cycles_around_the_crossing_sphere(void**) {
  const PlannerConfig config = crossing();
  assert_int_equal(config.planner.cycles, 10);
  assert_true(config.planner.arm_avoidance.enabled);
  Planner planner = make_planner(config);
  const Loop loop = run(planner, 60.0, 1.0);
  if (loop.time_done < 0.0) {
    std::fprintf(stderr, "not done: %s %s\n", to_string(loop.last.state), loop.last.fault);
    fail();
  }
  assert_true(loop.finite);
  ASSERT_BELOW(10.0, loop.cycles_at_done);  // the 10 cycles ran before the stop ended
  ASSERT_BELOW(0.0, loop.min_clearance);    // the flange never inside the sphere
  ASSERT_BELOW(0.0, loop.min_arm_clearance);
  ASSERT_BELOW(loop.last.goal_position_error, 1e-3);  // at the anchor
  ASSERT_BELOW(loop.end_speed, 1e-3);                 // at rest
  ASSERT_BELOW(loop.max_orientation_error, 0.05);     // held pointing down
  const int T = period_ticks(planner);
  std::fprintf(stderr,
               "min clearance flange %.4f m, arm %.4f m; done at %.2f s, %.2f cycles; 1 s later "
               "%.2e m from the anchor at %.2e m/s\n",
               loop.min_clearance, loop.min_arm_clearance, loop.time_done, loop.cycles_at_done,
               loop.last.goal_position_error, loop.end_speed);
  // The first cycle starts at rest; from the second on the DMP is on its limit cycle. Cycles
  // that the sphere disturbed (the field or the arm avoidance acted in them or in the one before)
  // are printed, not bounded; at least 4 of the cycles 3 to 10 are undisturbed.
  int undisturbed = 0;
  for (int c = 2; c <= 10; ++c) {
    const bool quiet = !disturbed(loop, c) && !disturbed(loop, c - 1);
    const double d = cycle_deviation(loop, c, T);
    std::fprintf(stderr, "cycle %d vs %d: %.5f mm%s\n", c, c - 1, 1e3 * d,
                 quiet ? "" : " (the sphere acted)");
    if (c >= 3 && quiet) {
      ASSERT_BELOW(d, 1e-3);
      ++undisturbed;
    }
  }
  assert_true(undisturbed >= 4);
  assert_true(disturbed(loop, 3));  // the sphere crossed during the cycles
}

// Without the sphere every cycle after the first repeats the one before to 1 mm.
static void the_cycles_repeat_after_the_first(void**) {
  PlannerConfig config = wiping();
  config.obstacles.clear();
  Planner planner = make_planner(config);
  const Loop loop = run(planner, 60.0);
  assert_true(loop.time_done >= 0.0);
  const int T = period_ticks(planner);
  for (int c = 2; c <= 10; ++c) {
    const double d = cycle_deviation(loop, c, T);
    std::fprintf(stderr, "no obstacle: cycle %d vs %d: %.5f mm\n", c, c - 1, 1e3 * d);
    if (c >= 3) ASSERT_BELOW(d, 1e-3);
  }
}

// A stop part-way through a cycle ends at the anchor at rest, without a step in the command; so
// do amplitude and anchor changes. Bound: twice the largest command change of an undisturbed run.
static void changes_and_a_stop_are_smooth(void**) {
  PlannerConfig config = wiping();
  config.obstacles.clear();
  double reference = 0.0;
  {
    config.planner.cycles = 6;
    Planner planner = make_planner(config);
    reference = max_command_step(run(planner, 60.0), 1.0);  // on the limit cycle, and the stop
  }
  config.planner.cycles = 0;  // until stopped
  Planner planner = make_planner(config);
  const Eigen::Vector3d moved(0.58, 0.03, 0.30);
  bool amplitude = false, anchor = false, stopped = false;
  const Loop loop = run(planner, 60.0, 1.0, [&](Planner& p) {
    if (!amplitude && p.cycles() >= 2.2) {
      assert_int_equal(static_cast<int>(p.set_amplitude(0.6)), static_cast<int>(Status::kOk));
      amplitude = true;
    }
    if (!anchor && p.cycles() >= 3.4) {
      assert_int_equal(static_cast<int>(p.set_goal(moved, std::nullopt)),
                       static_cast<int>(Status::kOk));
      anchor = true;
    }
    if (!stopped && p.cycles() >= 5.3) {
      assert_int_equal(static_cast<int>(p.stop()), static_cast<int>(Status::kOk));
      stopped = true;
    }
  });
  const double changed = max_command_step(loop, 2.2);
  std::fprintf(stderr,
               "max command step from the first change on: %.5f rad/s (undisturbed, from the "
               "second cycle on: %.5f; overall %.5f), done at %.2f s\n",
               changed, reference, loop.max_command_step, loop.time_done);
  assert_true(stopped && loop.time_done >= 0.0 && loop.finite);
  ASSERT_BELOW(changed, 2.0 * reference);
  ASSERT_BELOW((loop.last.measured_position - moved).norm(), 1e-3);
  ASSERT_BELOW(loop.end_speed, 1e-3);
  // After the stop the amplitude is no longer taken; an orientation is never (the held one).
  assert_int_equal(static_cast<int>(planner.set_amplitude(1.0)),
                   static_cast<int>(Status::kInvalidArgument));
  assert_int_equal(static_cast<int>(planner.set_goal(moved, Eigen::Quaterniond::Identity())),
                   static_cast<int>(Status::kInvalidArgument));
}

// Position mode (the orientation left free), and planner.start measured (no approach: the DMP
// starts 0.55 m from its anchor, which its filter moves there): 3 cycles, then done at the anchor
// at rest. The command's change per tick in the position-mode cycles is bounded as in the pose
// mode's, from the first tick after the approach's handover on (that tick, and the first tick of
// a measured start, step the command by the null-space centring that starts there: 0.2 and 2.2
// rad/s here, 0.59 and 0.37 rad/s for the discrete iiwa_cartesian.yaml and iiwa_6dof.yaml).
static void position_mode_and_a_measured_start(void**) {
  PlannerConfig config = wiping();
  config.obstacles.clear();
  config.planner.cycles = 3;
  double reference = 0.0;
  {
    Planner planner = make_planner(config);
    reference = max_command_step(run(planner, 60.0), 1.0);
  }
  for (const bool measured : {false, true}) {
    PlannerConfig variant = config;
    if (measured) {
      variant.planner.start = StartMode::kMeasured;
    } else {
      variant.planner.mode = ControlMode::kPosition;
    }
    Planner planner = make_planner(variant);
    const Loop loop = run(planner, 60.0, 1.0);
    const double step = max_command_step(loop, 0.001);
    std::fprintf(stderr,
                 "%s: done at %.2f s, %.2e m from the anchor, %.2e m/s; max command step after "
                 "the first tick %.5f rad/s (pose-mode cycles %.5f)\n",
                 measured ? "pose mode, measured start" : "position mode", loop.time_done,
                 loop.last.goal_position_error, loop.end_speed, step, reference);
    assert_true(loop.time_done >= 0.0 && loop.finite);
    ASSERT_BELOW(3.0, loop.cycles_at_done);
    ASSERT_BELOW(loop.last.goal_position_error, 1e-3);
    ASSERT_BELOW(loop.end_speed, 1e-3);
    if (!measured) ASSERT_BELOW(step, 2.0 * reference);
  }
}

// A stop during the approach: the DMP starts at the anchor with the amplitude's target 0, so it
// stays there, done without a cycle.
static void a_stop_before_the_start_ends_at_the_anchor(void**) {
  Planner planner = make_planner(wiping());
  bool stopped = false;
  const Loop loop = run(planner, 30.0, 0.5, [&](Planner& p) {
    if (!stopped && p.clock() >= 1.0) {
      assert_true(p.output().state == PlannerState::kApproaching);
      assert_true(p.stop() == Status::kOk);
      stopped = true;
    }
  });
  assert_true(loop.time_done >= 0.0 && loop.finite);
  ASSERT_BELOW(loop.cycles_at_done, 1.0);
  ASSERT_BELOW(loop.last.goal_position_error, 1e-3);
  ASSERT_BELOW(loop.end_speed, 1e-3);
}

// A discrete DMP has no stop or amplitude; a rhythmic one is refused in joint mode.
static void discrete_dmps_refuse_the_rhythmic_calls(void**) {
  Planner planner = make_planner(load_planner_config(repo_path("config/iiwa_6dof.yaml")));
  assert_int_equal(static_cast<int>(planner.stop()), static_cast<int>(Status::kInvalidArgument));
  assert_int_equal(static_cast<int>(planner.set_amplitude(0.5)),
                   static_cast<int>(Status::kInvalidArgument));
  ASSERT_NEAR(planner.cycles(), 0.0, 0.0);
}

DMPFIELD_TEST_MAIN(cmocka_unit_test(wiping_round_the_bottle_repeats_every_cycle),
                   cmocka_unit_test(wiping_runs_ten_cycles_around_the_crossing_sphere),
                   cmocka_unit_test(the_cycles_repeat_after_the_first),
                   cmocka_unit_test(changes_and_a_stop_are_smooth),
                   cmocka_unit_test(position_mode_and_a_measured_start),
                   cmocka_unit_test(a_stop_before_the_start_ends_at_the_anchor),
                   cmocka_unit_test(discrete_dmps_refuse_the_rhythmic_calls))
