// SPDX-License-Identifier: BSD-3-Clause
// The ODE simulator core in-process (no LCM): the model, pose and torques at start against
// kinematics and statics, velocity tracking, clamping, the limit guard, the watchdog and parameter
// validation (obstacles and contacts: arm_simulator_contacts_test.cpp; the obstacle set itself:
// tests/coupling/obstacle_set_test.cpp).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "sim/sim_fixtures.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::sim::ArmSimulator;
using dmpfield::test::default_parameters;
using dmpfield::test::idle;
using dmpfield::test::iiwa_model;
using dmpfield::test::run;
using dmpfield::test::start_q;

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
DMPFIELD_TEST_MAIN_WITH(
    sim_contact_cases,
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
    cmocka_unit_test(bad_parameters_are_rejected))
// clang-format on
