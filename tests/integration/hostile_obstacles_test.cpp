// Hostile obstacles against the real closed loop (tools/launch, dmp-planner, iiwa-sim, dmp-monitor
// in lockstep, over LCM multicast in a private network namespace), config/iiwa_6dof_obstacle.yaml.
// The test publishes the attacks on the same bus at 2 s of DMP time (issue 11's table):
// - a sphere of r 5 cm placed on the flange: iiwa-sim refuses it by the overlap rule (counted),
//   the planner takes it (for its lifetime of 0.3 s); the arm's limits hold in every status, the
//   run reaches the goal, no contact;
// - spheres of radius 1e308 and 100 m: refused by both nodes (counted), no contact, the goal is
//   reached.
// finish_launch checks the arm's position and velocity limits over every status of each run.
#include <array>
#include <string>

#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"
#include "integration/integration_support.hpp"
#include "lcm_test_support.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::obstacle_t;
using dmpfield::planner_state_t;
using dmpfield::test::FlatJson;
using dmpfield::test::LaunchResult;
using dmpfield::test::LcmTestBus;
using dmpfield::test::repo_path;
using dmpfield::test::sphere_obstacle;

constexpr double kAttackAt = 2.0;  // s of DMP time

// The ordinary end of a run: done, at the goal, nothing touched.
void expect_goal_without_contact(const LaunchResult& run) {
  const FlatJson& s = run.summary;
  assert_int_equal(run.exit_code, 0);
  assert_string_equal(s.text("state").c_str(), "done");
  assert_int_equal(static_cast<long long>(s.number("contacts")), 0);
  ASSERT_BELOW(s.number("goal_position_error_m"), 5e-3);
}

// The flange's position (m, world) at the latest status.
std::array<double, 3> flange_position(const LcmTestBus& bus) {
  static const dmpfield::SerialChain chain = dmpfield::SerialChain::from_urdf_file(
      repo_path("config/robots/iiwa14.urdf"), "iiwa_link_0", "iiwa_link_ee");
  dmpfield::ChainData data(chain);
  Eigen::VectorXd q(chain.num_joints());
  for (int j = 0; j < chain.num_joints(); ++j) q(j) = bus.status().joint_position_measured[j];
  dmpfield::forward_kinematics(chain, data, q);
  const Eigen::Vector3d p = dmpfield::frame_pose(data, chain.tip_frame()).translation();
  return {p.x(), p.y(), p.z()};
}

void obstacle_on_the_flange_is_refused_by_the_simulator(void**) {
  LcmTestBus bus;
  dmpfield::test::Script run =
      dmpfield::test::start_launch(repo_path("config/iiwa_6dof_obstacle.yaml"), {"--lockstep"});
  bus.wait_running(kAttackAt);
  const int configured = bus.status().num_obstacles;
  obstacle_t on_flange = sphere_obstacle(9, flange_position(bus), 0.05);
  on_flange.lifetime = 0.3;  // the planner drops it 0.3 s later
  bus.obstacles({on_flange});
  assert_true(bus.wait_until([&bus] { return bus.status().obstacles_rejected == 1; }, 10.0));
  assert_int_equal(bus.status().num_obstacles, configured);
  assert_int_equal(bus.status().num_contacts, 0);
  assert_string_equal(bus.status().fault.c_str(), "");
  assert_int_equal(bus.state().messages_rejected, 0);  // the planner has no overlap rule

  const LaunchResult result = dmpfield::test::finish_launch(run);
  expect_goal_without_contact(result);
  assert_int_equal(static_cast<long long>(result.summary.number("obstacles_rejected")), 1);
}

void absurd_radii_are_refused_by_both(void**) {
  LcmTestBus bus;
  dmpfield::test::Script run =
      dmpfield::test::start_launch(repo_path("config/iiwa_6dof_obstacle.yaml"), {"--lockstep"});
  bus.wait_running(kAttackAt);
  const int configured = bus.status().num_obstacles;
  bus.obstacles({sphere_obstacle(1, {0.5, 0.5, 0.5}, 1e308)});
  bus.obstacles({sphere_obstacle(2, {0.5, 0.5, 0.5}, 100.0)});
  assert_true(bus.wait_until(
      [&bus] { return bus.status().obstacles_rejected == 2 && bus.state().messages_rejected == 2; },
      10.0));
  assert_int_equal(bus.status().num_obstacles, configured);
  assert_int_equal(bus.status().num_contacts, 0);
  assert_true(bus.state().state == planner_state_t::RUNNING);

  const LaunchResult result = dmpfield::test::finish_launch(run);
  expect_goal_without_contact(result);
  assert_int_equal(static_cast<long long>(result.summary.number("obstacles_rejected")), 2);
  assert_int_equal(static_cast<long long>(result.summary.number("messages_rejected")), 2);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(obstacle_on_the_flange_is_refused_by_the_simulator),
    cmocka_unit_test(absurd_radii_are_refused_by_both))
// clang-format on
