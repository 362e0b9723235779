// SPDX-License-Identifier: BSD-3-Clause
// The planner's tick in kinematic closed loops: it reaches the report's goals, keeps the
// velocity and position limits, goes around obstacles, follows a new goal, and rejects
// configurations that do not fit.
#include <cmath>
#include <stdexcept>
#include <string>

#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/planner/planner.hpp"
#include "planner_support.hpp"
#include "scratch_dir.hpp"
#include "test_support.hpp"

using namespace dmpfield;
using dmpfield::test::repo_path;
using dmpfield::test::run_kinematically;

namespace {

PlannerConfig load(const char* name) { return load_planner_config(repo_path(name)); }

// The sim's default start: the first start configuration of docs/iiwa.md.
Eigen::VectorXd home() { return dmpfield::test::start_q(); }

}  // namespace

static void pose_mode_reaches_the_6dof_goal_within_the_limits(void**) {
  const PlannerConfig config = load("config/iiwa_6dof.yaml");
  Planner planner = make_planner(config);
  const auto run = run_kinematically(planner, home(), 40.0);
  assert_true(run.last.state == PlannerState::kDone);
  ASSERT_BELOW(run.last.goal_position_error, config.planner.goal_tolerance_position);
  ASSERT_BELOW(run.last.goal_orientation_error, config.planner.goal_tolerance_orientation);
  ASSERT_BELOW(run.max_velocity_ratio, config.planner.velocity_limit_fraction + 1e-12);
  ASSERT_BELOW(0.0, run.min_limit_margin);
  ASSERT_BELOW(run.max_tracking_error, 1e-3);
  ASSERT_BELOW(planner.tau() * 1.0, run.time_done);  // not before the DMP's own end
}

static void position_and_joint_modes_reach_their_goals(void**) {
  for (const char* name : {"config/iiwa_cartesian.yaml", "config/iiwa_joint_space.yaml",
                           "config/iiwa_obstacle_3d.yaml"}) {
    const PlannerConfig config = load(name);
    Planner planner = make_planner(config);
    const auto run = run_kinematically(planner, home(), 60.0);
    if (run.last.state != PlannerState::kDone) {
      std::fprintf(stderr, "%s: %s %s\n", name, to_string(run.last.state), run.last.fault);
      fail();
    }
    ASSERT_BELOW(run.last.goal_position_error, 5e-3);
    ASSERT_BELOW(run.max_velocity_ratio, config.planner.velocity_limit_fraction + 1e-12);
    ASSERT_BELOW(0.0, run.min_limit_margin);
  }
}

// No step in the command: from the approach's start at rest, at its hand-over to the DMP, at a
// DMP started at the measured pose, the command changes by at most 0.02 rad/s a tick (1 kHz:
// 20 rad/s^2; the null-space centring fades in, EQUATIONS.md). A start at the measured pose far
// from the joints' middle stepped by 0.37 rad/s before the fade.
static void the_command_never_steps(void**) {
  // Not iiwa_cartesian.yaml: its demonstration starts in motion, at 0.22 m/s, so its DMP does.
  // Not iiwa_obstacle_3d.yaml: a joint reaches its limit margin there and the limit guard takes
  // it out of the task at once (CartesianTask::command), a step of 2.1 rad/s in the others.
  // Not iiwa_joint_space.yaml: its demonstration, sin(t) on every joint, starts at 1 rad/s.
  for (const char* name : {"config/iiwa_6dof.yaml", "config/iiwa_6dof_obstacle.yaml",
                           "config/iiwa_elbow_obstacle.yaml", "config/iiwa_link_in_the_way.yaml"}) {
    for (const bool measured : {false, true}) {
      PlannerConfig config = load(name);
      if (measured) config.planner.start = StartMode::kMeasured;
      Planner planner = make_planner(config);
      const auto run = run_kinematically(planner, home(), 60.0);
      std::printf("%s%s: largest command step %.4f rad/s, %s\n", name,
                  measured ? " (start: measured)" : "", run.max_command_step,
                  to_string(run.last.state));
      assert_true(run.last.state == PlannerState::kDone);
      ASSERT_BELOW(run.max_command_step, 0.02);
    }
  }
}

static void the_coupling_keeps_the_flange_out_of_the_sphere(void**) {
  PlannerConfig config = load("config/iiwa_6dof_obstacle.yaml");
  const Obstacle sphere = config.obstacles.at(0);
  {
    Planner planner = make_planner(config);
    const auto run = run_kinematically(planner, home(), 40.0);
    assert_true(run.last.state == PlannerState::kDone);
    ASSERT_BELOW(0.1, run.min_clearance);  // the field acts on a sphere inflated by 8 cm
    ASSERT_BELOW(run.last.goal_position_error, 5e-3);
  }
  // The field switched off (lambda 0): the whole-arm avoidance alone keeps the links out.
  config.obstacles.at(0).lambda = 0.0;
  {
    Planner planner = make_planner(config);
    const auto run = run_kinematically(planner, home(), 40.0);
    assert_true(run.last.state == PlannerState::kDone);
    ASSERT_BELOW(config.planner.arm_avoidance.safety_distance - 5e-3, run.min_arm_clearance);
  }
  // Both off: the flange passes through the sphere.
  config.planner.arm_avoidance.enabled = false;
  Planner planner = make_planner(config);
  const auto run = run_kinematically(planner, home(), 40.0);
  ASSERT_BELOW(run.min_clearance, 0.0);
  ASSERT_BELOW(run.min_arm_clearance, 0.0);
  ASSERT_NEAR(sphere.radius, 0.05, 0.0);
}

static void live_obstacles_move_and_expire(void**) {
  PlannerConfig config = load("config/iiwa_6dof.yaml");
  Planner planner = make_planner(config);
  Obstacle moving = planner.obstacle_defaults();
  moving.position = Eigen::Vector3d(0.4, -0.2, 0.5);  // 30 cm below the start, moving up
  moving.velocity = Eigen::Vector3d(0.0, 0.0, 0.1);
  moving.radius = 0.05;
  assert_true(planner.obstacles().update(7, moving, 1.0, 0.0) == ObstacleUpdate::kAdded);
  const Eigen::VectorXd q = home();
  const Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
  const PlannerOutput& first = planner.tick(q, dq);
  ASSERT_NEAR(first.min_clearance, 0.3 - 0.05, 1e-6);
  for (int k = 0; k < 500; ++k) planner.tick(q, dq);
  // The 501st tick is 0.5 s after the first: the centre is 5 cm higher.
  ASSERT_NEAR(planner.output().min_clearance, 0.3 - 0.05 - 0.1 * 0.5, 1e-6);
  for (int k = 0; k < 600; ++k) planner.tick(q, dq);
  ASSERT_NEAR(static_cast<double>(planner.output().num_obstacles), 0.0, 0.0);  // expired
}

static void a_new_goal_during_the_motion_is_reached(void**) {
  const PlannerConfig config = load("config/iiwa_6dof.yaml");
  Planner planner = make_planner(config);
  const auto first = run_kinematically(planner, home(), 5.0);  // approach, half the motion
  assert_true(first.last.state == PlannerState::kRunning);
  const Eigen::Vector3d goal(-0.1, 0.45, 0.95);
  assert_true(planner.set_goal(Eigen::Vector3d(NAN, 0, 0), std::nullopt) ==
              Status::kInvalidArgument);
  assert_true(planner.set_goal(goal, std::nullopt) == Status::kOk);
  const auto second = run_kinematically(planner, first.q, 40.0);
  assert_true(second.last.state == PlannerState::kDone);
  ASSERT_BELOW((second.last.measured_position - goal).norm(), 2e-3);
  ASSERT_BELOW(second.max_velocity_ratio, config.planner.velocity_limit_fraction + 1e-12);
}

// Motion that settles: in every closed-loop configuration the arm is done (at the goal, at rest)
// by 1.7 tau after the DMP's start, and after tau the goal error never rises again outside the
// goal tolerance (by more than 0.5 mm above its smallest value since tau: the flange's tracking
// lag; the joint-space DMP drifts by 1.5 mm after tau, inside the 2 mm tolerance).
static void every_config_is_done_by_1_7_tau_and_settles_after_tau(void**) {
  for (const char* name :
       {"config/iiwa_6dof.yaml", "config/iiwa_6dof_obstacle.yaml", "config/iiwa_cartesian.yaml",
        "config/iiwa_joint_space.yaml", "config/iiwa_obstacle_3d.yaml"}) {
    const PlannerConfig config = load(name);
    Planner planner = make_planner(config);
    Eigen::VectorXd q = home();
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
    double smallest = INFINITY;
    double largest_rise = 0.0;
    double done_at = -1.0;
    for (int k = 0; k < 60000 && done_at < 0.0; ++k) {
      const PlannerOutput& out = planner.tick(q, dq);
      assert_true(out.state != PlannerState::kFault);
      dq = out.joint_velocity;
      q += dq * planner.period();
      if (out.state != PlannerState::kApproaching && out.time >= planner.tau()) {
        smallest = std::min(smallest, out.goal_position_error);
        if (out.goal_position_error > config.planner.goal_tolerance_position) {
          largest_rise = std::max(largest_rise, out.goal_position_error - smallest);
        }
      }
      if (out.state == PlannerState::kDone) done_at = out.time;
    }
    std::fprintf(stderr, "%s: done at %.3f tau, goal error rose by %.2e m after tau\n", name,
                 done_at / planner.tau(), largest_rise);
    ASSERT_BELOW(0.0, done_at);
    ASSERT_BELOW(done_at, 1.7 * planner.tau());
    ASSERT_BELOW(largest_rise, 5e-4);
  }
}

static void expect_config_error(const std::string& text, const char* needle) {
  const dmpfield::test::ScratchDir scratch;
  const std::string path = scratch.write("planner_test.yaml", text);
  dmpfield::test::expect_throw<std::exception>(
      [&] {
        const PlannerConfig config = load_planner_config(path);
        Planner planner = make_planner(config);
      },
      {needle});
}

static void configurations_that_do_not_fit_are_rejected(void**) {
  const std::string urdf = "  urdf: " + repo_path("config/robots/iiwa14.urdf") + "\n";
  const std::string demo3 =
      "demo: {type: min_accel, start: [0.4, -0.2, 0.8], goal: [-0.2, 0.4, 1.0], duration: 2}\n";
  // demo3 with a planner section of the URDF and these lines.
  const auto demo3_planner = [&](const std::string& lines) {
    return demo3 + "planner:\n" + urdf + lines;
  };
  expect_config_error(demo3_planner("  colour: red\n"), "planner.colour: unknown key");
  expect_config_error(demo3_planner("  mode: pose\n"), "needs an orientation in the demonstration");
  expect_config_error(demo3_planner("  mode: position\n  kp: [1, 2, 3]\n"), "planner.kp");
  expect_config_error(demo3_planner("  mode: position\n  start_configuration: [0, 0, 0]\n"),
                      "start_configuration has 3 values, expected 7");
  expect_config_error(demo3_planner("  mode: joint\n"),
                      "needs a demonstration of 7 joint positions");
  expect_config_error(demo3_planner("  mode: position\n  rate: 0\n"), "planner.rate = 0");
  expect_config_error(
      demo3 + "obstacles:\n  - {position: [0, 0]}\nplanner:\n" + urdf + "  mode: position\n",
      "obstacles[0].position");
  // A start the arm cannot reach.
  expect_config_error(
      "demo: {type: min_accel, start: [3, 0, 0.8], goal: [0.4, 0, 0.8], duration: 2}\n"
      "planner:\n" +
          urdf + "  mode: position\n  start_configuration: [0, 0, 0, 0, 0, 0, 0]\n",
      "no inverse kinematics solution");
  expect_config_error(
      "demo: {type: sine, amplitude: [3, 3, 3, 3, 3, 3, 3], frequency: [1, 1, 1, 1, 1, 1, 1],"
      " phase: [1.6, 1.6, 1.6, 1.6, 1.6, 1.6, 1.6], duration: 1}\n"
      "planner:\n" +
          urdf + "  mode: joint\n",
      "outside its limits");
  expect_config_error(demo3_planner("  mode: position\n  arm_avoidance: {safety_distance: 0.2}\n"),
                      "planner.arm_avoidance: arm_avoidance.influence_distance = 0.15");
  expect_config_error(demo3_planner("  mode: position\n  arm_avoidance: {gain: 0}\n"),
                      "planner.arm_avoidance.gain = 0");
  expect_config_error(demo3_planner("  mode: position\n  arm_avoidance: {radius: 1}\n"),
                      "planner.arm_avoidance.radius: unknown key");
}

DMPFIELD_TEST_MAIN(cmocka_unit_test(pose_mode_reaches_the_6dof_goal_within_the_limits),
                   cmocka_unit_test(the_command_never_steps),
                   cmocka_unit_test(position_and_joint_modes_reach_their_goals),
                   cmocka_unit_test(the_coupling_keeps_the_flange_out_of_the_sphere),
                   cmocka_unit_test(live_obstacles_move_and_expire),
                   cmocka_unit_test(a_new_goal_during_the_motion_is_reached),
                   cmocka_unit_test(every_config_is_done_by_1_7_tau_and_settles_after_tau),
                   cmocka_unit_test(configurations_that_do_not_fit_are_rejected))
