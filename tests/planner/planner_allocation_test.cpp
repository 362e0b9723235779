// SPDX-License-Identifier: BSD-3-Clause
// The planner's control tick allocates nothing, in every mode (with and without phase
// stopping), with obstacles changing, and through a hold and the resume after it.
#include "allocation_counter.hpp"
#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/planner/planner.hpp"
#include "planner_support.hpp"
#include "test_support.hpp"

using namespace dmpfield;
using dmpfield::test::allocations;

static void tick_allocates_nothing(void**) {
  for (const char* name : {"config/iiwa_6dof_obstacle.yaml", "config/iiwa_cartesian.yaml",
                           "config/iiwa_joint_space.yaml"})
    for (bool phase_stopping : {false, true}) {
      PlannerConfig config = load_planner_config(dmpfield::test::repo_path(name));
      if (phase_stopping) config.planner.phase_stopping = PhaseStoppingSettings{1e5, 1e3, 1e3};
      Planner planner = make_planner(config);
      Eigen::VectorXd q = dmpfield::test::start_q();
      Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
      Obstacle live = planner.obstacle_defaults();
      live.position = Eigen::Vector3d(0.3, 0.3, 0.3);
      live.velocity = Eigen::Vector3d(0.0, 0.01, 0.0);
      const std::size_t before = allocations();
      for (int k = 0; k < 30000; ++k) {
        const PlannerOutput& out = planner.tick(q, dq);
        dq = out.joint_velocity;
        q += dq * planner.period();
        if (k % 1000 == 0 && config.planner.mode != ControlMode::kJoint) {
          planner.obstacles().update(k / 1000, live, 0.5, planner.clock());
        }
        if (k == 20000 && config.planner.mode == ControlMode::kPose) {
          planner.set_goal(Eigen::Vector3d(-0.15, 0.4, 1.0), std::nullopt);
        }
        // A gap in the status at 15 s: holding, then the resume from the measured pose.
        while (k == 15000 && planner.clock() < 15.2) planner.hold("no status");
      }
      ASSERT_NEAR(static_cast<double>(allocations() - before), 0.0, 0.0);
      // The ticks ran the DMP (not a fault or a wait).
      assert_true(planner.output().state == PlannerState::kRunning ||
                  planner.output().state == PlannerState::kDone);
      ASSERT_BELOW(1.0, planner.output().time);
    }
}

// Whole-arm avoidance with 16 obstacles around the links, some of them moving into the arm, and
// live ones added, refreshed and expiring.
static void tick_with_arm_avoidance_allocates_nothing(void**) {
  const PlannerConfig config =
      load_planner_config(dmpfield::test::repo_path("config/iiwa_6dof.yaml"));
  assert_true(config.planner.arm_avoidance.enabled);
  Planner planner = make_planner(config);
  Eigen::VectorXd q = planner.start_configuration();
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
  const std::vector<Obstacle> near = dmpfield::test::obstacles_near_the_arm(planner, q, 16);
  int overrides = 0;
  const std::size_t before = allocations();
  for (int k = 0; k < 15000; ++k) {
    if (k % 1000 == 500) {  // from 0.5 s on, when the DMP runs
      for (int i = 0; i < 16; ++i) {
        Obstacle obstacle = near[i];
        obstacle.velocity = (i % 2 ? -0.02 : 0.02) * Eigen::Vector3d::UnitY();
        planner.obstacles().update(i, obstacle, 0.8, planner.clock());
      }
    }
    const PlannerOutput& out = planner.tick(q, dq);
    overrides += out.safety_override ? 1 : 0;
    dq = out.joint_velocity;
    q += dq * planner.period();
  }
  ASSERT_NEAR(static_cast<double>(allocations() - before), 0.0, 0.0);
  assert_true(overrides > 100);  // the constraints were active
  if (planner.output().state == PlannerState::kFault) {
    std::fprintf(stderr, "fault: %s\n", planner.output().fault);
    fail();
  }
}

// The rhythmic task (config/iiwa_wiping.yaml round its still bottle, a capsule, and
// config/iiwa_wiping_crossing.yaml round its moving sphere): the approach, the cycles, amplitude
// and anchor changes, a hold and the resume after it, and the stop to done.
static void rhythmic_tick_allocates_nothing(void**) {
  for (const char* file : {"config/iiwa_wiping.yaml", "config/iiwa_wiping_crossing.yaml"}) {
    PlannerConfig config = load_planner_config(dmpfield::test::repo_path(file));
    config.planner.cycles = 0;  // stopped below
    Planner planner = make_planner(config);
    Eigen::VectorXd q = dmpfield::test::start_q();
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
    const std::size_t before = allocations();
    for (int k = 0; k < 30000; ++k) {
      const PlannerOutput& out = planner.tick(q, dq);
      dq = out.joint_velocity;
      q += dq * planner.period();
      if (k == 12000) assert_true(planner.set_amplitude(0.7) == Status::kOk);
      if (k == 14000) {
        assert_true(planner.set_goal(Eigen::Vector3d(0.57, 0.02, 0.3), std::nullopt) ==
                    Status::kOk);
      }
      while (k == 16000 && planner.clock() < 16.2) planner.hold("no status");
      if (k == 20000) assert_true(planner.stop() == Status::kOk);
    }
    ASSERT_NEAR(static_cast<double>(allocations() - before), 0.0, 0.0);
    assert_true(planner.output().state == PlannerState::kDone);
    ASSERT_BELOW(4.0, planner.cycles());
  }
}

DMPFIELD_TEST_MAIN(cmocka_unit_test(tick_allocates_nothing),
                   cmocka_unit_test(rhythmic_tick_allocates_nothing),
                   cmocka_unit_test(tick_with_arm_avoidance_allocates_nothing))
