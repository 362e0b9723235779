// SPDX-License-Identifier: BSD-3-Clause
// The simulator's step allocates nothing once running: commands, obstacle updates (accepted and
// refused by the overlap rule), contacts (with contact joints), ODE's world step and the
// projection onto the joint limits, counted at the malloc level.
#include "allocation_counter.hpp"
#include "common/drake_iiwa.hpp"
#include "iiwa_sim/drake_driver.hpp"
#include "sim/sim_fixtures.hpp"
#include "test_support.hpp"

namespace {

void step_allocates_nothing(void**) {
  dmpfield::sim::ArmSimulator sim(dmpfield::test::iiwa_model(),
                                  dmpfield::test::default_parameters());
  dmpfield::Obstacle obstacle;
  obstacle.position = dmpfield::test::link4_origin();
  obstacle.radius = 0.1;
  obstacle.velocity = Eigen::Vector3d(0.0, 0.0, 0.05);
  sim.add_permanent_obstacle(obstacle);  // in contact: permanent obstacles are not refused
  dmpfield::Obstacle away = obstacle;
  away.position.x() += 0.5;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(7);
  v(0) = 0.2;
  const auto tick = [&] {
    const double now = sim.state().sim_time;
    sim.command_velocities(v.data(), sim.state().steps, now);
    assert_true(sim.add_or_update_obstacle(1, obstacle, 0.0, now) ==
                dmpfield::ObstacleUpdate::kOverlaps);
    sim.add_or_update_obstacle(2, away, 0.0, now);
    sim.step(now);
  };
  for (int i = 0; i < 200; ++i) tick();  // ODE sizes its step arena in the first steps
  const std::size_t before = dmpfield::test::allocations();
  for (int i = 0; i < 1000; ++i) tick();
  const std::size_t during = dmpfield::test::allocations() - before;
  assert_true(sim.state().contacts_total > 0);
  assert_int_equal(during, 0);
}

// Obstacles of every shape (issue 18): a table fixture, a box in contact with link 4 (ODE's convex
// test), a capsule and a plane, and a live id changing its shape every tick (the slot's geom
// replaced) allocate nothing either.
void shapes_allocate_nothing(void**) {
  dmpfield::sim::SimParameters parameters = dmpfield::test::default_parameters();
  dmpfield::Shape table;
  table.kind = dmpfield::ShapeKind::kPlane;
  parameters.fixtures = {table};
  dmpfield::sim::ArmSimulator sim(dmpfield::test::iiwa_model(), parameters);
  dmpfield::Obstacle box = dmpfield::test::sphere(dmpfield::test::link4_origin(), 0.0);
  box.shape = dmpfield::ShapeKind::kBox;
  box.half_extents = Eigen::Vector3d(0.05, 0.05, 0.05);
  box.velocity = Eigen::Vector3d(0.0, 0.0, 0.05);
  sim.add_permanent_obstacle(box);  // in contact
  dmpfield::Obstacle rod = dmpfield::test::sphere(Eigen::Vector3d(1.0, 1.0, 1.0), 0.05);
  rod.shape = dmpfield::ShapeKind::kCapsule;
  rod.half_length = 0.2;
  dmpfield::Obstacle wall = dmpfield::test::sphere(Eigen::Vector3d(-2.0, 0.0, 0.0), 0.0);
  wall.shape = dmpfield::ShapeKind::kPlane;
  wall.normal = Eigen::Vector3d(1.0, 0.0, 0.0);
  wall.velocity = Eigen::Vector3d(0.01, 0.0, 0.0);
  dmpfield::Obstacle ball = dmpfield::test::sphere(Eigen::Vector3d(1.0, -1.0, 1.0), 0.1);
  dmpfield::Obstacle far_box = box;
  far_box.position = Eigen::Vector3d(1.0, -1.0, 1.0);
  const dmpfield::Obstacle* shapes[] = {&ball, &far_box, &rod, &wall};
  int i = 0;
  const auto tick = [&] {
    const double now = sim.state().sim_time;
    sim.add_or_update_obstacle(3, *shapes[i++ % 4], 0.0, now);
    sim.add_or_update_obstacle(4, rod, 0.0, now);
    sim.add_or_update_obstacle(5, wall, 0.0, now);
    sim.step(now);
  };
  for (int k = 0; k < 200; ++k) tick();
  const std::size_t before = dmpfield::test::allocations();
  for (int k = 0; k < 1000; ++k) tick();
  const std::size_t during = dmpfield::test::allocations() - before;
  assert_true(sim.state().contacts_total > 0);
  assert_true((sim.state().contact_links & (1 << 4)) != 0);
  assert_int_equal(during, 0);
}

// iiwa-sim --protocol drake's per-step work: a command, the servo's targets, the status.
void drake_driver_allocates_nothing(void**) {
  const dmpfield::sim::ArmModel& model = dmpfield::test::iiwa_model();
  dmpfield::sim::ArmSimulator sim(model, dmpfield::test::default_parameters());
  dmpfield::sim::DrakeDriver driver(model.chain.lower_limits(), model.chain.upper_limits(),
                                    sim.state().q, sim.dt(), dmpfield::nodes::kDrakeStatusPeriod);
  ::drake::lcmt_iiwa_status status{};
  status.num_joints = 7;
  for (std::vector<double>* array :
       {&status.joint_position_measured, &status.joint_velocity_estimated,
        &status.joint_position_commanded, &status.joint_position_ipo, &status.joint_torque_measured,
        &status.joint_torque_commanded, &status.joint_torque_external}) {
    array->resize(7);
  }
  Eigen::VectorXd command = dmpfield::test::start_q();
  const auto tick = [&] {
    if (sim.state().steps % 5 == 0) {
      command[0] += 1e-3;
      driver.accept(command.data());
      driver.fill_status(sim.state(), status);
    }
    const double now = sim.state().sim_time;
    sim.command_velocities(driver.velocity_targets(sim.state().q).data(), 0, now);
    sim.step(now);
  };
  for (int i = 0; i < 200; ++i) tick();
  const std::size_t before = dmpfield::test::allocations();
  for (int i = 0; i < 1000; ++i) tick();
  assert_int_equal(dmpfield::test::allocations() - before, 0);
  assert_true(std::fabs(sim.state().q[0] - command[0]) < 2e-3);  // it followed
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(step_allocates_nothing),
    cmocka_unit_test(shapes_allocate_nothing),
    cmocka_unit_test(drake_driver_allocates_nothing))
// clang-format on
