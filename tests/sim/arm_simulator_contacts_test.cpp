// SPDX-License-Identifier: BSD-3-Clause
// The ODE simulator core in-process (no LCM), its obstacles: the overlap rule, contacts that push
// the arm or only sense, obstacle motion and lifetime, permanent obstacles, contacts that never
// break the joint limits, obstacles beyond the simulator's bounds refused, and an ODE failure
// that ends the process. Part of test_sim_core (its main():
// arm_simulator_test.cpp).
#include <ode/ode.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "sim/sim_fixtures.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::Obstacle;
using dmpfield::ObstacleUpdate;
using dmpfield::sim::ArmSimulator;
using dmpfield::test::default_parameters;
using dmpfield::test::idle;
using dmpfield::test::iiwa_model;
using dmpfield::test::run;
using dmpfield::test::sphere;
using dmpfield::test::start_q;

// The overlap rule: a live obstacle that would start inside the arm is refused, naming the link.
void obstacle_inside_the_arm_is_refused(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  const ObstacleUpdate update =
      sim.add_or_update_obstacle(1, sphere(dmpfield::test::link4_origin(), 0.1), 0.0, 0.0);
  assert_true(update == ObstacleUpdate::kOverlaps);
  const std::string reason = sim.refusal(update);
  assert_non_null(std::strstr(reason.c_str(), "overlaps iiwa_link_"));
  assert_int_equal(sim.state().num_obstacles, 0);
  // An update that would move a live obstacle into the arm is refused; the obstacle stays.
  const Eigen::Vector3d away = dmpfield::test::link4_origin() + Eigen::Vector3d(0.5, 0.0, 0.0);
  assert_true(sim.add_or_update_obstacle(1, sphere(away, 0.1), 0.0, 0.0) == ObstacleUpdate::kAdded);
  assert_true(sim.add_or_update_obstacle(1, sphere(dmpfield::test::link4_origin(), 0.1), 0.0,
                                         0.0) == ObstacleUpdate::kOverlaps);
  idle(sim, 10);
  assert_int_equal(sim.state().num_obstacles, 1);
  assert_int_equal(sim.state().contacts_total, 0);
}

// A sphere sweeping into link 4 at 1 m/s from 0.4 m away pushes it.
void obstacle_on_the_arm_pushes_it(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  Obstacle obstacle = sphere(dmpfield::test::link4_origin() + Eigen::Vector3d(0.4, 0.0, 0.0), 0.1);
  obstacle.velocity = Eigen::Vector3d(-1.0, 0.0, 0.0);
  assert_true(sim.add_or_update_obstacle(1, obstacle, 0.0, 0.0) == ObstacleUpdate::kAdded);
  while (sim.state().num_contacts == 0 && sim.state().sim_time < 0.5) idle(sim, 1);
  assert_true(sim.state().num_contacts > 0);
  // The sphere arriving on link 4's origin touches link 4 (body 4: moved by joint index 3), not
  // the base.
  assert_true((sim.state().contact_links & (1 << 4)) != 0);
  assert_int_equal(sim.state().contact_links & 1, 0);
  idle(sim, 200);
  assert_true(sim.state().contacts_total > 0);
  assert_int_equal(sim.state().num_obstacles, 1);
  ASSERT_BELOW(1e-3, (sim.state().q - start_q()).norm());
  assert_true(sim.state().q.allFinite());
  assert_true(sim.remove_obstacle(1));
  assert_false(sim.remove_obstacle(1));
  idle(sim, 1);
  assert_int_equal(sim.state().num_contacts, 0);
  assert_int_equal(sim.state().contact_links, 0);
  assert_int_equal(sim.state().num_obstacles, 0);
}

void sensing_only_contacts_do_not_push(void**) {
  dmpfield::sim::SimParameters parameters = default_parameters();
  parameters.collision_response = false;
  ArmSimulator sim(iiwa_model(), parameters);
  sim.add_permanent_obstacle(sphere(dmpfield::test::link4_origin(), 0.1));  // not refused
  idle(sim, 200);
  assert_true(sim.state().num_contacts > 0);
  assert_true(sim.state().contacts_total >= 200 * sim.state().num_contacts);
  ASSERT_BELOW((sim.state().q - start_q()).norm(), 1e-6);
}

// A sphere of r = 0.05 m at z = 0.08 m moving at -1 m/s along x from x = 2 m touches the base's
// cylinder (r = 0.08 m) when its centre reaches x = 0.13 m, at t = 1.87 s.
void moving_obstacle_arrives_on_time(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  Obstacle obstacle = sphere(Eigen::Vector3d(2.0, 0.0, 0.08), 0.05);
  obstacle.velocity = Eigen::Vector3d(-1.0, 0.0, 0.0);
  sim.add_or_update_obstacle(9, obstacle, 0.0, 0.0);
  double first_contact = -1.0;
  while (sim.state().sim_time < 2.0 && first_contact < 0.0) {
    const double before = sim.state().sim_time;
    sim.step(before);
    if (sim.state().num_contacts > 0) first_contact = before;
  }
  ASSERT_NEAR(first_contact, 1.87, 2e-3);
  assert_int_equal(sim.state().contact_links, 1);  // the base only
}

void obstacle_lifetime_expires(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  const Obstacle obstacle = sphere(Eigen::Vector3d(1.0, 1.0, 1.0), 0.1);
  sim.add_or_update_obstacle(2, obstacle, 0.1, 0.0);
  sim.add_or_update_obstacle(3, sphere(Eigen::Vector3d(-1.0, 1.0, 1.0), 0.1), 0.0, 0.0);
  int expired = 0;
  double expired_at = -1.0;
  while (sim.state().sim_time < 0.3) {
    const double now = sim.state().sim_time;
    if (now < 0.05) sim.add_or_update_obstacle(2, obstacle, 0.1, now);  // refreshed until 0.05 s
    const int count = sim.step(now).obstacles_expired;
    if (count > 0 && expired_at < 0.0) expired_at = now;
    expired += count;
  }
  assert_int_equal(expired, 1);
  ASSERT_NEAR(expired_at, 0.05 + 0.1, 2e-3);
  assert_int_equal(sim.state().num_obstacles, 1);
  sim.remove_all_obstacles();
  assert_int_equal(sim.state().num_obstacles, 0);
}

// A permanent obstacle moves as o + v t (the tip clearance is measured from there) and stays when
// the live ones are removed.
void permanent_obstacles_move_and_stay(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  Obstacle moving = sphere(Eigen::Vector3d(1.0, -1.0, 0.5), 0.1);
  moving.velocity = Eigen::Vector3d(0.0, 0.5, 0.0);
  sim.add_permanent_obstacle(moving);
  sim.add_or_update_obstacle(4, sphere(Eigen::Vector3d(-5.0, 5.0, 5.0), 0.1), 0.0, 0.0);
  idle(sim, 100);
  dmpfield::ChainData data(iiwa_model().chain);
  dmpfield::forward_kinematics(iiwa_model().chain, data, sim.state().q);
  const Eigen::Vector3d p_tip =
      dmpfield::frame_pose(data, iiwa_model().chain.tip_frame()).translation();
  const Eigen::Vector3d o = moving.position + sim.state().sim_time * Eigen::Vector3d(0, 0.5, 0);
  ASSERT_NEAR(sim.state().tip_clearance, (p_tip - o).norm() - 0.1, 1e-9);
  assert_int_equal(sim.state().num_obstacles, 2);
  sim.remove_all_obstacles();
  assert_int_equal(sim.state().num_obstacles, 1);
  assert_false(sim.remove_obstacle(-1));
  idle(sim, 1);
  assert_int_equal(sim.state().num_obstacles, 1);
}

// Bounds of one stress run: the largest |qd_j| / velocity limit and the largest distance (rad) by
// which a joint passed a position limit, over every step; false when a state was not finite.
struct Excursion {
  double speed_ratio = 0.0;
  double overshoot = 0.0;
  bool finite = true;
};

void track(const ArmSimulator& sim, Excursion& e) {
  const dmpfield::SerialChain& chain = iiwa_model().chain;
  const dmpfield::sim::SimState& state = sim.state();
  e.finite = e.finite && state.q.allFinite() && state.qd.allFinite() && state.tau.allFinite();
  for (int j = 0; j < 7; ++j) {
    const dmpfield::JointLimits& limits = chain.limits(j);
    e.speed_ratio = std::max(e.speed_ratio, std::abs(state.qd(j)) / limits.velocity);
    e.overshoot = std::max({e.overshoot, state.q(j) - limits.upper, limits.lower - state.q(j)});
  }
}

// Obstacles the overlap rule would refuse (permanent ones are not subject to it) deep inside every
// link and on the flange, and spheres sweeping through the arm at the bounds' 5 m/s, with the arm
// holding and with it driven at full speed: whatever touches the arm, no joint passes a position
// limit (1e-3 rad) or its speed limit (0.1 %), and the state stays finite.
void contacts_never_break_the_joint_limits(void**) {
  const dmpfield::sim::ArmModel& model = iiwa_model();
  dmpfield::ChainData data(model.chain);
  dmpfield::forward_kinematics(model.chain, data, start_q());
  std::vector<Obstacle> cases;
  const Eigen::Vector3d flange = dmpfield::frame_pose(data, model.chain.tip_frame()).translation();
  cases.push_back(sphere(flange, 0.05));
  for (int b = 1; b < static_cast<int>(model.bodies.size()); ++b) {
    const Eigen::Isometry3d X_WL = dmpfield::frame_pose(data, model.bodies[b].frame);
    cases.push_back(sphere(X_WL * model.bodies[b].p_LCm, 0.1));
  }
  const std::vector<Eigen::Vector3d> directions = {Eigen::Vector3d(1.0, 0.0, 0.0),
                                                   Eigen::Vector3d(0.0, 1.0, 0.0),
                                                   Eigen::Vector3d(0.0, 0.6, -0.8)};
  const std::vector<Eigen::Vector3d> targets = {flange, dmpfield::test::link4_origin()};
  for (const Eigen::Vector3d& direction : directions) {
    for (const Eigen::Vector3d& target : targets) {
      Obstacle moving = sphere(target - 0.5 * direction, 0.1);  // there at t = 0.1 s
      moving.velocity = 5.0 * direction;
      cases.push_back(moving);
    }
  }
  Excursion all;
  for (const Obstacle& obstacle : cases) {
    for (const bool commanded : {false, true}) {
      ArmSimulator sim(model, default_parameters());
      sim.add_permanent_obstacle(obstacle);
      Eigen::VectorXd v = Eigen::VectorXd::Zero(7);
      if (commanded) v = model.chain.velocity_limits();  // full speed towards the upper limits
      Excursion e;
      for (int i = 0; i < 1500; ++i) {
        if (commanded) sim.command_velocities(v.data(), i, sim.state().sim_time);
        sim.step(sim.state().sim_time);
        track(sim, e);
      }
      assert_true(sim.state().contacts_total > 0);
      assert_true(sim.state().fault[0] == '\0');
      all.speed_ratio = std::max(all.speed_ratio, e.speed_ratio);
      all.overshoot = std::max(all.overshoot, e.overshoot);
      all.finite = all.finite && e.finite;
    }
  }
  std::printf(
      "contact stress: %zu obstacles x 2 runs: max |qd| / limit %.4f, max limit overshoot "
      "%.3g rad\n",
      cases.size(), all.speed_ratio, all.overshoot);
  assert_true(all.finite);
  ASSERT_BELOW(all.speed_ratio, 1.001);
  ASSERT_BELOW(all.overshoot, 1e-3);
}

// An input that made ODE fail (a sphere of radius 1e308: "assertion !bSafeNormalize4Fault" in
// dWorldStep) is refused at the simulator's own bounds, permanent or live; the arm steps on.
void obstacle_beyond_the_bounds_is_refused(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  bool thrown = false;
  try {
    sim.add_permanent_obstacle(sphere(dmpfield::test::link4_origin(), 1e308));
  } catch (const std::invalid_argument& e) {
    thrown = std::strstr(e.what(), "radius = 1e+308 m, expected <= 100 m") != nullptr;
    std::printf("refused: %s\n", e.what());
  }
  assert_true(thrown);
  Obstacle far = sphere(Eigen::Vector3d(2e4, 0.0, 0.0), 0.1);
  assert_true(sim.add_or_update_obstacle(1, far, 0.0, 0.0) == ObstacleUpdate::kInvalid);
  Obstacle fast = sphere(Eigen::Vector3d(1.0, 1.0, 1.0), 0.1);
  fast.velocity = Eigen::Vector3d(2e3, 0.0, 0.0);
  assert_true(sim.add_or_update_obstacle(2, fast, 0.0, 0.0) == ObstacleUpdate::kInvalid);
  assert_int_equal(sim.state().num_obstacles, 0);
  for (int i = 0; i < 100; ++i) assert_false(sim.step(sim.state().sim_time).fault);
  assert_true(sim.state().fault[0] == '\0');
  ASSERT_BELOW((sim.state().q - start_q()).norm(), 1e-3);
}

// If ODE fails anyway (here its debug handler called as dWorldStep's assertions call it), the
// process ends at once with the fault line and kOdeFailureExitCode, without unwinding through
// ODE (a forked child, whose stderr is read here).
void ode_failure_ends_the_process(void**) {
  int err[2];
  assert_int_equal(pipe(err), 0);
  std::fflush(nullptr);
  const pid_t child = fork();
  assert_true(child >= 0);
  if (child == 0) {
    dup2(err[1], 2);
    close(err[0]);
    ArmSimulator sim(iiwa_model(), default_parameters());
    sim.step(0.0);
    dDebug(3, "forced by the test at step %d", 1);
    _exit(0);  // not reached
  }
  close(err[1]);
  std::string text;
  char buffer[512];
  for (ssize_t n; (n = read(err[0], buffer, sizeof(buffer))) > 0;) text.append(buffer, n);
  close(err[0]);
  int status = 0;
  assert_int_equal(waitpid(child, &status, 0), child);
  std::printf("child: %s", text.c_str());
  assert_true(WIFEXITED(status));
  assert_int_equal(WEXITSTATUS(status), ArmSimulator::kOdeFailureExitCode);
  assert_non_null(std::strstr(
      text.c_str(),
      "iiwa-sim: fatal: ODE internal error 3: forced by the test at step 1; the simulator exits"));
}

}  // namespace

// clang-format off
DMPFIELD_TEST_CASES(
    sim_contact_cases,
    cmocka_unit_test(obstacle_inside_the_arm_is_refused),
    cmocka_unit_test(obstacle_on_the_arm_pushes_it),
    cmocka_unit_test(sensing_only_contacts_do_not_push),
    cmocka_unit_test(moving_obstacle_arrives_on_time),
    cmocka_unit_test(obstacle_lifetime_expires),
    cmocka_unit_test(permanent_obstacles_move_and_stay),
    cmocka_unit_test(contacts_never_break_the_joint_limits),
    cmocka_unit_test(obstacle_beyond_the_bounds_is_refused),
    cmocka_unit_test(ode_failure_ends_the_process))
// clang-format on
