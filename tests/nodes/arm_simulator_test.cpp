// The ODE simulator core in-process (no LCM): pose and torques at start against kinematics and
// statics, velocity tracking, clamping, the limit guard, the watchdog, obstacle contacts and
// motion (the obstacle set itself: tests/coupling/obstacle_set_test.cpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "nodes/sim_fixtures.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::Obstacle;
using dmpfield::ObstacleUpdate;
using dmpfield::sim::ArmSimulator;
using dmpfield::test::default_parameters;
using dmpfield::test::iiwa_model;
using dmpfield::test::start_q;

// Steps n times, commanding v before every step (sim time as the clock).
void run(ArmSimulator& sim, const Eigen::VectorXd& v, int n) {
  for (int i = 0; i < n; ++i) {
    sim.command_velocities(v.data(), sim.state().steps, sim.state().sim_time);
    sim.step(sim.state().sim_time);
  }
}

void idle(ArmSimulator& sim, int n) {
  for (int i = 0; i < n; ++i) sim.step(sim.state().sim_time);
}

Obstacle sphere(const Eigen::Vector3d& position, double radius) {
  Obstacle obstacle;
  obstacle.position = position;
  obstacle.velocity = Eigen::Vector3d::Zero();
  obstacle.radius = radius;
  return obstacle;
}

void model_has_a_body_per_joint(void**) {
  const dmpfield::sim::ArmModel& model = iiwa_model();
  assert_int_equal(model.chain.num_joints(), 7);
  assert_int_equal(model.bodies.size(), 8);
  const double masses[] = {5.0, 5.76, 6.35, 3.5, 3.5, 3.5, 1.8, 1.2};
  for (int b = 0; b < 8; ++b) {
    ASSERT_NEAR(model.bodies[b].mass, masses[b], 1e-12);
    assert_true(model.bodies[b].shapes.size() >= 1);
  }
  ASSERT_NEAR(model.bodies[2].p_LCm.y(), 0.059, 1e-12);
  ASSERT_NEAR(model.bodies[7].I_Cm(2, 2), 0.001, 1e-12);
}

void merge_mass_parallel_axis(void**) {
  dmpfield::sim::ArmBody body;
  const Eigen::Matrix3d zero = Eigen::Matrix3d::Zero();
  dmpfield::sim::merge_mass(2.0, Eigen::Vector3d(1.0, 0.0, 0.0), zero, body);
  dmpfield::sim::merge_mass(2.0, Eigen::Vector3d(-1.0, 0.0, 0.0), zero, body);
  ASSERT_NEAR(body.mass, 4.0, 1e-15);
  ASSERT_NEAR(body.p_LCm.norm(), 0.0, 1e-15);
  ASSERT_NEAR(body.I_Cm(0, 0), 0.0, 1e-15);
  ASSERT_NEAR(body.I_Cm(1, 1), 4.0, 1e-15);  // 2 point masses of 2 kg at 1 m
  ASSERT_NEAR(body.I_Cm(2, 2), 4.0, 1e-15);
  dmpfield::sim::merge_mass(4.0, Eigen::Vector3d(0.0, 0.0, 3.0),
                            Eigen::Vector3d(0.1, 0.2, 0.3).asDiagonal().toDenseMatrix(), body);
  ASSERT_NEAR(body.p_LCm.z(), 1.5, 1e-15);
  // About the new centre: 8 kg split at +-1.5 m along z adds 4 * 1.5^2 * 2 = 18 to Ixx and Iyy.
  ASSERT_NEAR(body.I_Cm(0, 0), 0.0 + 0.1 + 18.0, 1e-12);
  ASSERT_NEAR(body.I_Cm(1, 1), 4.0 + 0.2 + 18.0, 1e-12);
  ASSERT_NEAR(body.I_Cm(2, 2), 4.0 + 0.3, 1e-12);
}

void initial_state_is_initial_q(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  const Eigen::VectorXd q0 = start_q();
  for (int j = 0; j < 7; ++j) {
    ASSERT_NEAR(sim.state().q(j), q0(j), 1e-9);
    ASSERT_NEAR(sim.state().qd(j), 0.0, 1e-12);
  }
  assert_true(sim.state().watchdog_engaged);
  assert_int_equal(sim.state().joints_at_limit, 0);
  assert_int_equal(sim.state().steps, 0);
}

void holds_against_gravity(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  idle(sim, 1000);
  for (int j = 0; j < 7; ++j) ASSERT_NEAR(sim.state().q(j), start_q()(j), 1e-6);
  ASSERT_NEAR(sim.state().sim_time, 1.0, 1e-12);
}

// At rest, each motor holds the weight of the bodies it carries:
// tau_j = -a_j . sum_{k >= j} (c_k - p_j) x (m_k g), g = (0, 0, -9.81).
void holding_torques_match_statics(void**) {
  const dmpfield::sim::ArmModel& model = iiwa_model();
  ArmSimulator sim(model, default_parameters());
  idle(sim, 20);
  dmpfield::ChainData data(model.chain);
  dmpfield::forward_kinematics(model.chain, data, start_q());
  const Eigen::Vector3d gravity(0.0, 0.0, -ArmSimulator::kGravity);
  for (int j = 0; j < 7; ++j) {
    const Eigen::Isometry3d& X_WJ = dmpfield::frame_pose(data, model.chain.joint_frame(j));
    const Eigen::Vector3d a = X_WJ.linear() * model.chain.joint_axis(j);
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
    for (int k = j; k < 7; ++k) {
      const dmpfield::sim::ArmBody& body = model.bodies[k + 1];
      const Eigen::Vector3d c = dmpfield::frame_pose(data, body.frame) * body.p_LCm;
      moment += (c - X_WJ.translation()).cross(body.mass * gravity);
    }
    ASSERT_NEAR(sim.state().tau(j), -a.dot(moment), 1e-3);
  }
  assert_true(std::fabs(sim.state().tau(1)) > 1.0);
}

void constant_velocity_moves_by_v_t(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  Eigen::VectorXd v(7);
  v << 0.3, -0.2, 0.25, 0.5, -0.4, 0.35, -0.6;
  run(sim, v, 400);
  const double t = sim.state().sim_time;
  ASSERT_NEAR(t, 0.4, 1e-12);
  for (int j = 0; j < 7; ++j) {
    // The torque-limited motors need a few steps to reach v: allow 5 steps of lag.
    ASSERT_NEAR(sim.state().q(j) - start_q()(j), v(j) * t, 5.0 * sim.dt() * std::fabs(v(j)) + 1e-9);
    ASSERT_NEAR(sim.state().qd(j), v(j), 1e-6);
    ASSERT_NEAR(sim.state().qd_target(j), v(j), 0.0);
  }
  assert_int_equal(sim.state().command_utime, 399);
  assert_false(sim.state().watchdog_engaged);
}

void velocity_beyond_limit_is_clamped(void**) {
  const dmpfield::sim::ArmModel& model = iiwa_model();
  ArmSimulator sim(model, default_parameters());
  Eigen::VectorXd v = Eigen::VectorXd::Zero(7);
  v(0) = 10.0;
  v(4) = -50.0;
  const dmpfield::sim::CommandOutcome outcome = sim.command_velocities(v.data(), 0, 0.0);
  assert_int_equal(outcome.clamped_joints, 2);
  assert_true(outcome.resumed);
  run(sim, v, 100);
  ASSERT_NEAR(sim.state().qd_target(0), model.chain.limits(0).velocity, 0.0);
  ASSERT_NEAR(sim.state().qd_target(4), -model.chain.limits(4).velocity, 0.0);
  ASSERT_BELOW(std::fabs(sim.state().qd(0)), model.chain.limits(0).velocity + 1e-6);
  ASSERT_BELOW(std::fabs(sim.state().qd(4)), model.chain.limits(4).velocity + 1e-6);
  ASSERT_NEAR(sim.state().q(0) - start_q()(0), model.chain.limits(0).velocity * 0.1, 1e-4);
}

void guard_velocity_stops_at_limits(void**) {
  using dmpfield::sim::guard_velocity;
  const double dt = 1e-3;
  const double a = 10.0;
  ASSERT_NEAR(guard_velocity(1.0, 0.0, -1.0, 1.0, dt, a), 1.0, 0.0);
  ASSERT_NEAR(guard_velocity(1.0, 0.96, -1.0, 1.0, dt, a), std::sqrt(2.0 * a * 0.04), 1e-12);
  ASSERT_NEAR(guard_velocity(1.0, 1.0 - 1e-6, -1.0, 1.0, dt, a), 1e-3, 1e-9);  // d / dt
  ASSERT_NEAR(guard_velocity(1.0, 1.0, -1.0, 1.0, dt, a), 0.0, 0.0);
  ASSERT_NEAR(guard_velocity(1.0, 1.2, -1.0, 1.0, dt, a), 0.0, 0.0);
  ASSERT_NEAR(guard_velocity(-1.0, 1.2, -1.0, 1.0, dt, a), -1.0, 0.0);
  ASSERT_NEAR(guard_velocity(-2.0, -0.99, -1.0, 1.0, dt, a), -std::sqrt(2.0 * a * 0.01), 1e-12);
  ASSERT_NEAR(guard_velocity(-2.0, -1.5, -1.0, 1.0, dt, a), 0.0, 0.0);
  ASSERT_NEAR(guard_velocity(0.0, 1.5, -1.0, 1.0, dt, a), 0.0, 0.0);
  // Braking from v0 at a stops exactly at the limit: distance v0^2 / (2 a) is never exceeded.
  double q = 0.0;
  for (int i = 0; i < 2000; ++i) q += dt * guard_velocity(1.0, q, -1.0, 1.0, dt, a);
  ASSERT_BELOW(q, 1.0 + 1e-15);
  ASSERT_NEAR(q, 1.0, 1e-9);
}

void joint_never_passes_its_limit(void**) {
  const dmpfield::sim::ArmModel& model = iiwa_model();
  ArmSimulator sim(model, default_parameters());
  Eigen::VectorXd v = Eigen::VectorXd::Zero(7);
  v(6) = 2.3;   // joint 7 towards +3.054 rad from 1.169 rad: there in 0.82 s
  v(1) = -1.4;  // joint 2 towards -2.094 rad from -0.184 rad: there in 1.36 s
  double max_q6 = -10.0;
  double min_q1 = 10.0;
  for (int i = 0; i < 1800; ++i) {
    run(sim, v, 1);
    max_q6 = std::max(max_q6, sim.state().q(6));
    min_q1 = std::min(min_q1, sim.state().q(1));
  }
  ASSERT_BELOW(max_q6, model.chain.limits(6).upper + 1e-6);
  ASSERT_BELOW(model.chain.limits(1).lower - 1e-6, min_q1);
  ASSERT_NEAR(sim.state().q(6), model.chain.limits(6).upper, 1e-4);
  ASSERT_NEAR(sim.state().q(1), model.chain.limits(1).lower, 1e-4);
  ASSERT_NEAR(sim.state().qd_target(6), 0.0, 1e-6);
  assert_int_equal(sim.state().joints_at_limit, (1 << 6) | (1 << 1));
  v(6) = -1.0;  // away from the limit is allowed
  run(sim, v, 10);
  ASSERT_NEAR(sim.state().qd(6), -1.0, 1e-4);
}

void watchdog_holds_after_timeout(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  Eigen::VectorXd v = Eigen::VectorXd::Zero(7);
  v(3) = 0.5;
  run(sim, v, 100);
  const double last_command = sim.state().sim_time - sim.dt();
  int engaged_events = 0;
  while (sim.state().sim_time < last_command + 0.2) {
    const double now = sim.state().sim_time;
    engaged_events += sim.step(now).watchdog_engaged ? 1 : 0;
    const double t = sim.state().sim_time;
    if (now - last_command <= 0.049) {
      ASSERT_NEAR(sim.state().qd(3), 0.5, 1e-4);
      assert_false(sim.state().watchdog_engaged);
    } else if (t >= last_command + 0.06) {
      assert_true(sim.state().watchdog_engaged);
      for (int j = 0; j < 7; ++j) ASSERT_NEAR(sim.state().qd(j), 0.0, 1e-6);
    }
  }
  assert_int_equal(engaged_events, 1);
  const dmpfield::sim::CommandOutcome outcome =
      sim.command_velocities(v.data(), 7, sim.state().sim_time);
  assert_true(outcome.resumed);
  run(sim, v, 20);
  assert_false(sim.state().watchdog_engaged);
  ASSERT_NEAR(sim.state().qd(3), 0.5, 1e-6);
}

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

// An input that makes ODE fail (a sphere of radius 1e308: "assertion !bSafeNormalize4Fault" in
// dWorldStep; the nodes refuse it, a permanent obstacle is not checked here): no abort, the arm is
// held at its last good pose and the fault is reported.
void ode_failure_holds_the_arm(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  sim.add_permanent_obstacle(sphere(dmpfield::test::link4_origin(), 1e308));
  int faults = 0;
  for (int i = 0; i < 300; ++i) faults += sim.step(sim.state().sim_time).fault ? 1 : 0;
  assert_int_equal(faults, 1);
  std::printf("fault: %s\n", sim.state().fault);
  assert_non_null(std::strstr(sim.state().fault, "ODE"));
  assert_true(sim.state().q.allFinite());
  ASSERT_BELOW((sim.state().q - start_q()).norm(), 1e-3);
  ASSERT_BELOW(sim.state().qd.norm(), 1e-9);
  Eigen::VectorXd v = Eigen::VectorXd::Constant(7, 0.5);
  const Eigen::VectorXd held = sim.state().q;
  run(sim, v, 50);  // commands are ignored after a fault
  ASSERT_BELOW((sim.state().q - held).norm(), 1e-12);
}

template <class F>
void expect_invalid(F f, const std::string& part) {
  dmpfield::test::expect_throw<std::invalid_argument>(f, {part});
}

void bad_parameters_are_rejected(void**) {
  dmpfield::sim::SimParameters p = default_parameters();
  p.initial_q.resize(6);
  expect_invalid([&] { ArmSimulator sim(iiwa_model(), p); }, "initial_q has 6 entries");
  p = default_parameters();
  p.initial_q(3) = -2.5;
  expect_invalid([&] { ArmSimulator sim(iiwa_model(), p); }, "initial_q[3] = -2.5");
  p = default_parameters();
  p.dt = 0.0;
  expect_invalid([&] { ArmSimulator sim(iiwa_model(), p); }, "dt");
  p = default_parameters();
  p.contact_stiffness = -1.0;
  expect_invalid([&] { ArmSimulator sim(iiwa_model(), p); }, "contact_stiffness");
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(model_has_a_body_per_joint),
    cmocka_unit_test(merge_mass_parallel_axis),
    cmocka_unit_test(initial_state_is_initial_q),
    cmocka_unit_test(holds_against_gravity),
    cmocka_unit_test(holding_torques_match_statics),
    cmocka_unit_test(constant_velocity_moves_by_v_t),
    cmocka_unit_test(velocity_beyond_limit_is_clamped),
    cmocka_unit_test(guard_velocity_stops_at_limits),
    cmocka_unit_test(joint_never_passes_its_limit),
    cmocka_unit_test(watchdog_holds_after_timeout),
    cmocka_unit_test(obstacle_inside_the_arm_is_refused),
    cmocka_unit_test(obstacle_on_the_arm_pushes_it),
    cmocka_unit_test(sensing_only_contacts_do_not_push),
    cmocka_unit_test(moving_obstacle_arrives_on_time),
    cmocka_unit_test(obstacle_lifetime_expires),
    cmocka_unit_test(permanent_obstacles_move_and_stay),
    cmocka_unit_test(contacts_never_break_the_joint_limits),
    cmocka_unit_test(ode_failure_holds_the_arm),
    cmocka_unit_test(bad_parameters_are_rejected))
// clang-format on
