// SPDX-License-Identifier: BSD-3-Clause
// The planner's stall states (issue 17) in kinematic closed loops on config/iiwa_6dof.yaml (a
// straight flange path):
// - a sphere placed on the path, head on (its surface 10 cm ahead of the DMP along its velocity,
//   at 2 s): with the static field kStalled with the reason, the arm held at the DMP (no jump),
//   also after tau; removed, the motion goes on by itself to the goal; with the dynamic field a
//   stall (then the same) or the goal; with the modulation field the goal, never stalled;
// - a goal set inside a sphere, and a sphere arriving on the goal: kGoalBlocked at the next tick;
//   the goal free again: back to running, and done;
// - a sphere clear of the goal point but not of link 7 at the goal pose (the body rigid with the
//   flange): kGoalBlocked at the next tick, naming the link; a sphere just far enough from it is
//   not; removed, done;
// - the ticks of all this allocate nothing.
#include <cmath>
#include <cstring>
#include <string>

#include "allocation_counter.hpp"
#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/planner/planner.hpp"
#include "planner_support.hpp"
#include "test_support.hpp"

using namespace dmpfield;

namespace {

const Eigen::Vector3d kGoal(-0.2, 0.4, 1.0);  // m, the demonstration's goal

PlannerConfig head_on_config() {
  PlannerConfig c = load_planner_config(dmpfield::test::repo_path("config/iiwa_6dof.yaml"));
  return c;
}

constexpr double kRadius = 0.05;  // m

Obstacle sphere(const Planner& planner, const Eigen::Vector3d& centre, FieldType field) {
  Obstacle o = planner.obstacle_defaults();
  o.position = centre;
  o.velocity = Eigen::Vector3d::Zero();
  o.radius = kRadius;
  o.field = field;
  o.semi_axes.resize(0);
  return o;
}

// The arm as a perfect velocity source, ticked until until(out) or `seconds` pass; the largest
// step of the desired flange position between ticks (m) and the smallest clearance (m).
struct Loop {
  Planner& planner;
  Eigen::VectorXd q = dmpfield::test::start_q();
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
  double max_desired_step = 0.0;
  double min_clearance = INFINITY;
  bool stalled = false;
  Eigen::Vector3d last_desired = Eigen::Vector3d::Constant(NAN);

  template <class Until>
  const PlannerOutput& run(double seconds, Until until) {
    const int ticks = static_cast<int>(seconds / planner.period());
    for (int k = 0; k < ticks; ++k) {
      const PlannerOutput& out = planner.tick(q, dq);
      dq = out.joint_velocity;
      q += dq * planner.period();
      if (out.state != PlannerState::kApproaching && out.state != PlannerState::kWaiting) {
        if (last_desired.allFinite()) {
          max_desired_step =
              std::max(max_desired_step, (out.desired_position - last_desired).norm());
        }
        last_desired = out.desired_position;
      }
      min_clearance = std::min(min_clearance, out.min_clearance);
      stalled = stalled || out.state == PlannerState::kStalled;
      if (out.state == PlannerState::kFault || until(out)) break;
    }
    return planner.output();
  }
};

bool is(const PlannerOutput& out, PlannerState state) { return out.state == state; }

// Runs to DMP time 2 s and places sphere `id` of `field` head on: its surface 10 cm ahead of the
// DMP's position along its velocity.
void place_head_on(Loop& loop, int id, FieldType field) {
  loop.run(30.0, [](const PlannerOutput& out) { return out.time >= 2.0; });
  const PlannerOutput& out = loop.planner.output();
  assert_true(out.state == PlannerState::kRunning);
  const Eigen::Vector3d ahead = out.desired_velocity.head<3>().normalized();
  loop.planner.obstacles().update(
      id, sphere(loop.planner, out.desired_position + (0.1 + kRadius) * ahead, field), 0.0,
      loop.planner.clock());
}

// Ticks until the goal is reached, removing sphere `id` once a stall has been reported (and held
// for 5 s); the outcome: done, and whether a stall was reported.
bool done_removing_on_stall(Loop& loop, int id, const PlannerConfig& config) {
  Planner& planner = loop.planner;
  const PlannerOutput& first = loop.run(40.0, [](const PlannerOutput& out) {
    return is(out, PlannerState::kStalled) || is(out, PlannerState::kDone);
  });
  const bool stalled = first.state == PlannerState::kStalled;
  if (stalled) {
    const std::string reason = first.fault;
    std::fprintf(stderr, "stalled at t %.2f s: %s\n", first.time, first.fault);
    assert_true(reason.rfind("stalled ", 0) == 0);
    assert_true(reason.find(" m from the goal, obstacle " + std::to_string(id) + " at ") !=
                std::string::npos);
    ASSERT_BELOW(0.1, first.goal_position_error);  // short of the goal, in front of the sphere
    ASSERT_BELOW(0.0, first.min_clearance);        // outside the sphere
    // Held: the state stays, the arm tracks the DMP in front of the sphere, nothing times out.
    const PlannerOutput& held =
        loop.run(5.0, [](const PlannerOutput& out) { return !is(out, PlannerState::kStalled); });
    assert_true(held.state == PlannerState::kStalled);
    // (The arm avoidance may hold a link a few mm off the DMP's flange pose near the sphere.)
    ASSERT_BELOW((held.desired_position - held.measured_position).norm(), 0.02);
    // Removed: goes on by itself and arrives.
    assert_true(planner.obstacles().remove(id) == ObstacleUpdate::kRemoved);
  }
  const PlannerOutput& done =
      loop.run(60.0, [](const PlannerOutput& out) { return is(out, PlannerState::kDone); });
  if (done.state != PlannerState::kDone) {
    std::fprintf(stderr, "not done: %s %s\n", to_string(done.state), done.fault);
    fail();
  }
  ASSERT_BELOW(done.goal_position_error, config.planner.goal_tolerance_position);
  ASSERT_BELOW(0.0, loop.min_clearance);
  ASSERT_BELOW(loop.max_desired_step, 2e-3);  // no jump of the desired pose (m per tick)
  return stalled;
}

// Khatib's static field head on: the local minimum in front of the sphere, reported as a stall;
// the sphere removed, the arm goes on to the goal.
void head_on_static_sphere_stalls_and_goes_on_when_removed(void**) {
  const PlannerConfig config = head_on_config();
  Planner planner = make_planner(config);
  Loop loop{planner};
  place_head_on(loop, 2, FieldType::kStatic);
  assert_true(done_removing_on_stall(loop, 2, config));
}

// The dynamic field head on: a stall reported (then the sphere removed), or the goal reached; in
// this kinematic loop it slides around the sphere and arrives.
void head_on_dynamic_sphere_stalls_or_is_passed(void**) {
  const PlannerConfig config = head_on_config();
  Planner planner = make_planner(config);
  Loop loop{planner};
  place_head_on(loop, 2, FieldType::kDynamic);
  const bool stalled = done_removing_on_stall(loop, 2, config);
  std::fprintf(stderr, "head on, dynamic: %s\n", stalled ? "stalled" : "passed");
}

void head_on_modulation_sphere_is_passed(void**) {
  const PlannerConfig config = head_on_config();
  Planner planner = make_planner(config);
  Loop loop{planner};
  place_head_on(loop, 2, FieldType::kModulation);
  const PlannerOutput& done =
      loop.run(60.0, [](const PlannerOutput& out) { return is(out, PlannerState::kDone); });
  std::fprintf(stderr, "head on, modulation: %s %s, min clearance %.3f m\n", to_string(done.state),
               done.fault, loop.min_clearance);
  assert_true(done.state == PlannerState::kDone);
  assert_false(loop.stalled);
  ASSERT_BELOW(0.0, loop.min_clearance);
  ASSERT_BELOW(done.goal_position_error, config.planner.goal_tolerance_position);
}

void goal_inside_a_sphere_is_reported_at_once(void**) {
  const PlannerConfig config = head_on_config();
  Planner planner = make_planner(config);
  Loop loop{planner};
  loop.run(30.0, [](const PlannerOutput& out) { return out.time >= 3.0; });
  assert_true(planner.output().state == PlannerState::kRunning);
  // A goal set inside a sphere: the next tick. The sphere 22 cm from the demonstration's goal,
  // clear of the flange and of link 7 there.
  const Eigen::Vector3d blocked_goal(0.0, 0.4, 1.0);
  planner.obstacles().update(
      3, sphere(planner, blocked_goal + Eigen::Vector3d(0.02, 0, 0), FieldType::kDynamic), 0.0,
      planner.clock());
  loop.run(0.01, [](const PlannerOutput&) { return true; });
  assert_true(planner.output().state == PlannerState::kRunning);  // nor on the goal pose
  assert_true(planner.set_goal(blocked_goal, std::nullopt) == Status::kOk);
  const PlannerOutput& blocked = loop.run(0.01, [](const PlannerOutput&) { return true; });
  std::fprintf(stderr, "goal set inside: %s: %s\n", to_string(blocked.state), blocked.fault);
  assert_true(blocked.state == PlannerState::kGoalBlocked);
  assert_string_equal(blocked.fault, "goal inside obstacle 3, 0.030 m deep");
  // The demonstration's goal again (free), the sphere gone: the next tick runs.
  assert_true(planner.set_goal(kGoal, std::nullopt) == Status::kOk);
  planner.obstacles().remove(3);
  assert_true(loop.run(0.01, [](const PlannerOutput&) { return true; }).state ==
              PlannerState::kRunning);
  // A sphere arriving on that goal: the next tick.
  planner.obstacles().update(4, sphere(planner, kGoal, FieldType::kDynamic), 0.0, planner.clock());
  const PlannerOutput& arrived = loop.run(0.01, [](const PlannerOutput&) { return true; });
  assert_true(arrived.state == PlannerState::kGoalBlocked);
  assert_string_equal(arrived.fault, "goal inside obstacle 4, 0.050 m deep");
  // Held there for long (no timeout), then removed: the motion goes on and arrives.
  loop.run(45.0, [](const PlannerOutput& out) { return !is(out, PlannerState::kGoalBlocked); });
  assert_true(planner.output().state == PlannerState::kGoalBlocked);
  planner.obstacles().remove(4);
  const PlannerOutput& done =
      loop.run(60.0, [](const PlannerOutput& out) { return is(out, PlannerState::kDone); });
  assert_true(done.state == PlannerState::kDone);
  ASSERT_BELOW(done.goal_position_error, config.planner.goal_tolerance_position);
  ASSERT_BELOW(loop.max_desired_step, 2e-3);
}

// A sphere that moves onto the goal blocks it at the tick it arrives: the planner keeps its
// goal check from one tick to the next only while no obstacle moves (ObstacleSet::revision).
void sphere_moving_onto_the_goal_blocks_it_when_it_arrives(void**) {
  const PlannerConfig config = head_on_config();
  Planner planner = make_planner(config);
  Loop loop{planner};
  loop.run(30.0, [](const PlannerOutput& out) { return out.time >= 3.0; });
  assert_true(planner.output().state == PlannerState::kRunning);
  // From 0.4 m above the goal, coming down at 0.1 m/s: the goal is inside once the centre is
  // within kRadius, (0.4 - kRadius) / 0.1 = 3.5 s after it was sent.
  const double sent = planner.clock();
  Obstacle falling = sphere(planner, kGoal + Eigen::Vector3d(0.0, 0.0, 0.4), FieldType::kDynamic);
  falling.velocity = Eigen::Vector3d(0.0, 0.0, -0.1);
  planner.obstacles().update(6, falling, 0.0, sent);
  const PlannerOutput& blocked =
      loop.run(10.0, [](const PlannerOutput& out) { return is(out, PlannerState::kGoalBlocked); });
  std::fprintf(stderr, "sphere moving onto the goal: %s after %.3f s: %s\n",
               to_string(blocked.state), planner.clock() - sent, blocked.fault);
  assert_true(blocked.state == PlannerState::kGoalBlocked);
  ASSERT_BELOW(planner.clock() - sent, (0.4 - kRadius) / 0.1 + 2.0 * planner.period());
}

// Link 7 of the iiwa's URDF is a cylinder of radius 6 cm and length 4.5 cm on the flange's axis,
// ending at the flange: a capsule of radius 6 cm whose segment ends at the flange point. A sphere
// of radius kRadius whose centre lies `lateral` from the goal point along the goal frame's x axis
// is lateral - kRadius from the goal point and lateral - kRadius - 0.06 from link 7.
// The demonstration's goal orientation (config/iiwa_6dof.yaml, w x y z).
const Eigen::Quaterniond kGoalOrientation(0.9593662, 0.24496563, -0.09901602, 0.09901602);

Eigen::Vector3d beside_the_goal(double lateral) {
  return kGoal + lateral * (kGoalOrientation.normalized() * Eigen::Vector3d::UnitX());
}

void goal_pose_blocked_for_the_wrist_is_reported_at_once(void**) {
  const PlannerConfig config = head_on_config();
  const double safety = config.planner.arm_avoidance.safety_distance;
  Planner planner = make_planner(config);
  Loop loop{planner};
  loop.run(30.0, [](const PlannerOutput& out) { return out.time >= 3.0; });
  assert_true(planner.output().state == PlannerState::kRunning);
  // 1 cm from link 7 at the goal pose (7 cm from the goal point): blocked at the next tick.
  planner.obstacles().update(
      5, sphere(planner, beside_the_goal(kRadius + 0.06 + 0.01), FieldType::kDynamic), 0.0,
      planner.clock());
  const PlannerOutput& blocked = loop.run(0.01, [](const PlannerOutput&) { return true; });
  std::fprintf(stderr, "sphere beside the goal pose: %s: %s\n", to_string(blocked.state),
               blocked.fault);
  assert_true(blocked.state == PlannerState::kGoalBlocked);
  assert_non_null(
      std::strstr(blocked.fault, "goal pose puts iiwa_link_7 at 0.010 m from obstacle 5"));
  // At the safety distance from link 7 (plus 1 mm): reachable, so not blocked.
  planner.obstacles().update(
      5, sphere(planner, beside_the_goal(kRadius + 0.06 + safety + 1e-3), FieldType::kDynamic), 0.0,
      planner.clock());
  assert_true(loop.run(0.01, [](const PlannerOutput&) { return true; }).state ==
              PlannerState::kRunning);
  // Blocked again, then removed: the motion goes on and arrives.
  planner.obstacles().update(
      5, sphere(planner, beside_the_goal(kRadius + 0.06 + 0.01), FieldType::kDynamic), 0.0,
      planner.clock());
  loop.run(5.0, [](const PlannerOutput& out) { return !is(out, PlannerState::kGoalBlocked); });
  assert_true(planner.output().state == PlannerState::kGoalBlocked);
  planner.obstacles().remove(5);
  const PlannerOutput& done =
      loop.run(60.0, [](const PlannerOutput& out) { return is(out, PlannerState::kDone); });
  assert_true(done.state == PlannerState::kDone);
  ASSERT_BELOW(done.goal_position_error, config.planner.goal_tolerance_position);
  ASSERT_BELOW(loop.max_desired_step, 2e-3);
}

void stalled_and_blocked_ticks_allocate_nothing(void**) {
  const PlannerConfig config = head_on_config();
  Planner planner = make_planner(config);
  Loop loop{planner};
  place_head_on(loop, 2, FieldType::kStatic);
  const std::size_t before = dmpfield::test::allocations();
  loop.run(40.0, [](const PlannerOutput& out) { return is(out, PlannerState::kStalled); });
  loop.run(1.0, [](const PlannerOutput&) { return false; });
  planner.obstacles().update(4, sphere(planner, kGoal, FieldType::kDynamic), 0.0, planner.clock());
  loop.run(1.0, [](const PlannerOutput&) { return false; });
  planner.obstacles().remove(4);
  planner.obstacles().remove(2);
  loop.run(2.0, [](const PlannerOutput&) { return false; });
  ASSERT_NEAR(static_cast<double>(dmpfield::test::allocations() - before), 0.0, 0.0);
  assert_true(loop.stalled);
  assert_true(planner.output().state == PlannerState::kRunning);
}

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(head_on_static_sphere_stalls_and_goes_on_when_removed),
                   cmocka_unit_test(head_on_dynamic_sphere_stalls_or_is_passed),
                   cmocka_unit_test(head_on_modulation_sphere_is_passed),
                   cmocka_unit_test(goal_inside_a_sphere_is_reported_at_once),
                   cmocka_unit_test(sphere_moving_onto_the_goal_blocks_it_when_it_arrives),
                   cmocka_unit_test(goal_pose_blocked_for_the_wrist_is_reported_at_once),
                   cmocka_unit_test(stalled_and_blocked_ticks_allocate_nothing))
