// SPDX-License-Identifier: BSD-3-Clause
// The planner through faults, in kinematic closed loops (perfect velocity tracking) on the iiwa
// model: holding without status and resuming from wherever the arm is then (a restarted
// simulator puts it back at its initial configuration), and a planner started with the arm
// part-way along its motion. Every resume starts the DMP at the measured pose (desired pose =
// measured pose, at rest): no jump, and the obstacle coupling acts during the return.
#include <cmath>

#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/planner/planner.hpp"
#include "planner_support.hpp"
#include "test_support.hpp"

namespace dmpfield::test {
namespace {

// config/sim.yaml's initial_q, the start configuration of iiwa_6dof_obstacle.yaml (rad).
Eigen::VectorXd initial_q() { return start_q(); }

PlannerConfig obstacle_config() {
  return load_planner_config(repo_path("config/iiwa_6dof_obstacle.yaml"));
}

// Runs planner kinematically from q until its DMP time reaches dmp_time; returns the arm's q.
Eigen::VectorXd run_until(Planner& planner, Eigen::VectorXd q, double dmp_time) {
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
  while (!(planner.output().state == PlannerState::kRunning && planner.output().time >= dmp_time)) {
    const PlannerOutput& out = planner.tick(q, dq);
    assert_int_not_equal(out.state, PlannerState::kFault);
    dq = out.joint_velocity;
    q += dq * planner.period();
    assert_true(planner.clock() < 60.0);
  }
  return q;
}

// The first tick after a resume: no jump. The desired pose is the measured one, so the task asks
// for (almost) nothing; what the command holds is the null space's centring of the joints
// (null_space_gain x their normalised offset from mid-range), as on every tick, far below the
// limits.
void expect_smooth_resume(const PlannerOutput& out, const SerialChain& chain) {
  assert_int_equal(out.state, PlannerState::kRunning);
  ASSERT_BELOW((out.desired_position - out.measured_position).norm(), 1e-5);
  ASSERT_BELOW(out.desired_orientation.angularDistance(out.measured_orientation), 1e-5);
  for (int j = 0; j < 7; ++j) {
    ASSERT_BELOW(std::fabs(out.joint_velocity[j]) / chain.velocity_limits()[j], 0.3);
  }
}

void hold_commands_zero_and_keeps_its_reason(void**) {
  Planner planner = make_planner(obstacle_config());
  const Eigen::VectorXd q = run_until(planner, initial_q(), 3.0);
  const double clock = planner.clock();
  for (int k = 0; k < 100; ++k) {
    const PlannerOutput& out = planner.hold("no IIWA_STATUS for 0.05 s");
    assert_int_equal(out.state, PlannerState::kHolding);
    assert_string_equal(out.fault, "no IIWA_STATUS for 0.05 s");
    ASSERT_NEAR(out.joint_velocity.cwiseAbs().maxCoeff(), 0.0, 0.0);
  }
  ASSERT_NEAR(planner.clock(), clock + 100 * planner.period(), 1e-9);
  // Back at the same pose: the DMP re-enters at the demonstrated point nearest to it.
  const PlannerOutput& out = planner.tick(q, Eigen::VectorXd::Zero(7));
  expect_smooth_resume(out, planner.chain());
  assert_string_equal(out.fault, "");
  ASSERT_NEAR(out.time, 3.0, 0.5);  // the DMP leads the demonstration a little here
  // Waiting (no status yet) and fault are not left by hold().
  Planner waiting = make_planner(obstacle_config());
  assert_int_equal(waiting.hold("no status").state, PlannerState::kWaiting);
}

// A restarted simulator: the arm is back at its initial configuration after the planner held at
// 6 s. The DMP restarts there (the nearest demonstrated point is the start), never toward the
// old desired pose, and goes around the obstacle again to the goal.
void resume_after_the_arm_moved_restarts_from_the_measured_pose(void**) {
  Planner planner = make_planner(obstacle_config());
  run_until(planner, initial_q(), 6.0);
  const Eigen::Vector3d desired_before = planner.output().desired_position;
  for (int k = 0; k < 200; ++k) planner.hold("no status");
  const PlannerOutput& out = planner.tick(initial_q(), Eigen::VectorXd::Zero(7));
  expect_smooth_resume(out, planner.chain());
  ASSERT_BELOW(0.3, (out.desired_position - desired_before).norm());
  ASSERT_BELOW(out.time, 0.1);
  const KinematicRun run = run_kinematically(planner, initial_q(), 40.0);
  assert_int_equal(run.last.state, PlannerState::kDone);
  ASSERT_BELOW(run.last.goal_position_error, 2e-3);
  ASSERT_BELOW(0.0, run.min_clearance);
  ASSERT_BELOW(run.max_velocity_ratio, 1.0);
  ASSERT_BELOW(0.0, run.min_limit_margin);
}

// A planner started with the arm where another one left it at 7.5 s (next to the obstacle):
// it re-enters the DMP there instead of approaching the start (which would cross the obstacle
// in joint space), and finishes the motion from there.
void start_part_way_reenters_the_dmp(void**) {
  Planner first = make_planner(obstacle_config());
  const Eigen::VectorXd q = run_until(first, initial_q(), 7.5);
  Planner planner = make_planner(obstacle_config());
  const PlannerOutput& out = planner.tick(q, Eigen::VectorXd::Zero(7));
  expect_smooth_resume(out, planner.chain());
  ASSERT_NEAR(out.time, 7.5, 1.0);
  const KinematicRun run = run_kinematically(planner, q, 40.0);
  assert_int_equal(run.last.state, PlannerState::kDone);
  ASSERT_BELOW(run.last.goal_position_error, 2e-3);
  ASSERT_BELOW(0.0, run.min_clearance);
  ASSERT_BELOW(run.max_velocity_ratio, 1.0);
  // Done within the rest of the motion (tau = 10 s) plus settling, not a whole new motion.
  ASSERT_BELOW(run.time_done, 10.0);
}

// At the start configuration (the first 5 % of the path) the planner approaches as before.
void start_at_the_start_approaches(void**) {
  Planner planner = make_planner(obstacle_config());
  assert_int_equal(planner.tick(initial_q(), Eigen::VectorXd::Zero(7)).state,
                   PlannerState::kApproaching);
}

// Held while approaching (the DMP had not started): the resume starts as a first status, a new
// approach from the pose measured then, and the motion completes.
void hold_while_approaching_approaches_again(void**) {
  Planner planner = make_planner(obstacle_config());
  Eigen::VectorXd q = initial_q();
  q[6] += 0.5;  // the flange turned about its axis, at the start position: an approach of ~2 s
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
  for (int k = 0; k < 200; ++k) {
    const PlannerOutput& out = planner.tick(q, dq);
    assert_int_equal(out.state, PlannerState::kApproaching);
    dq = out.joint_velocity;
    q += dq * planner.period();
  }
  for (int k = 0; k < 100; ++k) planner.hold("no status");
  q[6] -= 0.2;  // the arm moved meanwhile
  const PlannerOutput& out = planner.tick(q, Eigen::VectorXd::Zero(7));
  assert_int_equal(out.state, PlannerState::kApproaching);
  ASSERT_BELOW(out.joint_velocity.cwiseAbs().maxCoeff(), 0.3);
  const KinematicRun run = run_kinematically(planner, q, 40.0);
  assert_int_equal(run.last.state, PlannerState::kDone);
  ASSERT_BELOW(run.last.goal_position_error, 2e-3);
  ASSERT_BELOW(run.max_velocity_ratio, 1.0);
}

}  // namespace
}  // namespace dmpfield::test

using namespace dmpfield::test;
DMPFIELD_TEST_MAIN(cmocka_unit_test(hold_commands_zero_and_keeps_its_reason),
                   cmocka_unit_test(resume_after_the_arm_moved_restarts_from_the_measured_pose),
                   cmocka_unit_test(start_part_way_reenters_the_dmp),
                   cmocka_unit_test(start_at_the_start_approaches),
                   cmocka_unit_test(hold_while_approaching_approaches_again))
