// The simulator's step allocates nothing once running: commands, obstacle updates, contacts
// (with contact joints) and ODE's world step, counted at the malloc level.
#include "allocation_counter.hpp"
#include "nodes/sim_fixtures.hpp"
#include "test_support.hpp"

namespace {

void step_allocates_nothing(void**) {
  dmpfield::sim::ArmSimulator sim(dmpfield::test::iiwa_model(),
                                  dmpfield::test::default_parameters());
  dmpfield::Obstacle obstacle;
  obstacle.position = dmpfield::test::link4_origin();
  obstacle.radius = 0.1;
  obstacle.velocity = Eigen::Vector3d(0.0, 0.0, 0.05);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(7);
  v(0) = 0.2;
  const auto tick = [&] {
    const double now = sim.state().sim_time;
    sim.command_velocities(v.data(), sim.state().steps, now);
    sim.add_or_update_obstacle(1, obstacle, 0.0, now);
    sim.step(now);
  };
  for (int i = 0; i < 200; ++i) tick();  // ODE sizes its step arena in the first steps
  const std::size_t before = dmpfield::test::allocations();
  for (int i = 0; i < 1000; ++i) tick();
  const std::size_t during = dmpfield::test::allocations() - before;
  assert_true(sim.state().contacts_total > 0);
  assert_int_equal(during, 0);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(step_allocates_nothing))
// clang-format on
