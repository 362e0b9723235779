// SPDX-License-Identifier: BSD-3-Clause
// The iiwa 14 chain's inverse kinematics (round trips, a point offset, an unreachable target,
// option checks, the report's start configurations) and the damped pseudo-inverse identities.
// Part of test_kinematics (its main(): kinematics_test.cpp).
#include <array>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include "iiwa_start.hpp"
#include "kinematics/fixtures.hpp"
#include "test_support.hpp"

using dmpfield::ChainData;
using dmpfield::SerialChain;
using dmpfield::test::expect_throw;
using dmpfield::test::rotation_log;
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

namespace {

// The report's 6-DOF start pose (docs/iiwa.md) for the flange.
Eigen::Isometry3d start_pose() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0.4, -0.2, 0.8);
  X.linear() = Eigen::Quaterniond(0.68512454, -0.17494102, 0.68512454, -0.17494102)
                   .normalized()
                   .toRotationMatrix();
  return X;
}

void ik_round_trips(void**) {
  const SerialChain chain = dmpfield::test::iiwa_chain();
  ChainData data(chain);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int sample = 0; sample < 20; ++sample) {
    const Eigen::VectorXd q_true = dmpfield::test::random_configuration(chain, rng, 0.3);
    dmpfield::forward_kinematics(chain, data, q_true);
    const Eigen::Isometry3d X_W_target = dmpfield::frame_pose(data, chain.tip_frame());
    Eigen::VectorXd q = q_true;
    for (int j = 0; j < 7; ++j) q[j] += noise(rng);
    const dmpfield::IkResult result = dmpfield::inverse_kinematics(
        chain, data, chain.tip_frame(), Eigen::Vector3d::Zero(), X_W_target, {}, q);
    assert_true(result.converged);
    assert_true(result.within_limits);
    ASSERT_BELOW(result.position_error, 1e-6);
    ASSERT_BELOW(result.orientation_error, 1e-6);
    dmpfield::forward_kinematics(chain, data, q);
    const Eigen::Isometry3d& X_WE = dmpfield::frame_pose(data, chain.tip_frame());
    ASSERT_BELOW((X_WE.translation() - X_W_target.translation()).norm(), 1e-6);
    ASSERT_BELOW(rotation_log(X_W_target.linear() * X_WE.linear().transpose()).norm(), 1e-6);
  }
}

void ik_point_offset_round_trip(void**) {
  const SerialChain chain = dmpfield::test::iiwa_chain();
  ChainData data(chain);
  const Eigen::Vector3d p_FP(0.02, -0.01, 0.1);
  Eigen::VectorXd q(7);
  q << 0.3, 0.5, -0.2, -1.2, 0.4, 0.9, -0.5;
  dmpfield::forward_kinematics(chain, data, q);
  Eigen::Isometry3d X_W_target = dmpfield::frame_pose(data, chain.tip_frame());
  X_W_target.translation() = X_W_target * p_FP;
  q.array() += 0.05;
  const dmpfield::IkResult result =
      dmpfield::inverse_kinematics(chain, data, chain.tip_frame(), p_FP, X_W_target, {}, q);
  assert_true(result.converged);
  const Vector6 e = dmpfield::pose_error(data, chain.tip_frame(), p_FP, X_W_target);
  ASSERT_BELOW(e.norm(), 2e-6);
}

void ik_unreachable_stays_within_limits(void**) {
  const SerialChain chain = dmpfield::test::iiwa_chain();
  ChainData data(chain);
  Eigen::Isometry3d X_W_target = Eigen::Isometry3d::Identity();
  X_W_target.translation() = Eigen::Vector3d(2.0, 0.0, 0.5);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(7, 0.2);
  dmpfield::IkOptions options;
  options.max_iterations = 50;
  const dmpfield::IkResult result = dmpfield::inverse_kinematics(
      chain, data, chain.tip_frame(), Eigen::Vector3d::Zero(), X_W_target, options, q);
  assert_false(result.converged);
  assert_int_equal(result.iterations, 50);
  assert_true(result.within_limits);
  ASSERT_BELOW(0.5, result.position_error);
}

void ik_options_validated(void**) {
  dmpfield::IkOptions options;
  options.validate();
  options.max_iterations = 0;
  expect_throw<std::invalid_argument>([&] { options.validate(); }, {"max_iterations = 0"});
  options = {};
  options.tolerance_position = -1.0;
  expect_throw<std::invalid_argument>([&] { options.validate(); }, {"tolerance_position"});
}

void start_configurations_reach_start_pose(void**) {
  const SerialChain chain = dmpfield::test::iiwa_chain();
  ChainData data(chain);
  const Eigen::Isometry3d X_W_start = start_pose();
  const std::array<double, 7> configurations[2] = {
      dmpfield::test::kIiwaStartQ,
      {-1.661057, 0.991119, -0.817984, 1.653402, 1.590024, 0.701021, 0.120245}};
  for (const auto& values : configurations) {
    Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(values.data(), 7);
    dmpfield::forward_kinematics(chain, data, q);
    const Vector6 e =
        dmpfield::pose_error(data, chain.tip_frame(), Eigen::Vector3d::Zero(), X_W_start);
    std::printf("start configuration: position error %.3g m, orientation error %.3g rad\n",
                e.head<3>().norm(), e.tail<3>().norm());
    ASSERT_BELOW(e.head<3>().norm(), 1e-5);
    ASSERT_BELOW(e.tail<3>().norm(), 1e-5);
    for (int j = 0; j < 7; ++j) {
      ASSERT_BELOW(chain.limits(j).lower, q[j]);
      ASSERT_BELOW(q[j], chain.limits(j).upper);
    }
    // The printed q has 6 decimals; IK to 1e-10 shows how far the exact solution is.
    dmpfield::IkOptions options;
    options.tolerance_position = 1e-10;
    options.tolerance_orientation = 1e-10;
    const dmpfield::IkResult result = dmpfield::inverse_kinematics(
        chain, data, chain.tip_frame(), Eigen::Vector3d::Zero(), X_W_start, options, q);
    assert_true(result.converged);
    assert_true(result.within_limits);
    std::printf("  refined by IK in %d iterations, |dq| = %.3g rad\n", result.iterations,
                (q - Eigen::Map<const Eigen::VectorXd>(values.data(), 7)).norm());
    ASSERT_BELOW((q - Eigen::Map<const Eigen::VectorXd>(values.data(), 7)).norm(), 1e-4);
  }
}

Matrix6X random_jacobian(const SerialChain& chain, ChainData& data, std::mt19937& rng) {
  dmpfield::forward_kinematics(chain, data, dmpfield::test::random_configuration(chain, rng, 0.3));
  Matrix6X J(6, chain.num_joints());
  dmpfield::frame_jacobian(chain, data, chain.tip_frame(), Eigen::Vector3d::Zero(), J);
  return J;
}

void damped_pinv_inverts_well_conditioned(void**) {
  const SerialChain chain = dmpfield::test::iiwa_chain();
  ChainData data(chain);
  dmpfield::DampedPinvWorkspace ws(7);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int sample = 0; sample < 10; ++sample) {
    const Matrix6X J = random_jacobian(chain, data, rng);
    const Eigen::JacobiSVD<Matrix6X> svd(J);
    ASSERT_BELOW(1e-2, svd.singularValues()[5]);
    Vector6 v;
    for (int i = 0; i < 6; ++i) v[i] = uniform(rng);
    Eigen::VectorXd q_dot(7);
    for (const double damping : {0.0, 1e-6}) {
      assert_true(dmpfield::damped_pinv_compute(J, damping, ws) == dmpfield::PinvStatus::kOk);
      assert_true(dmpfield::damped_pinv_apply(ws, v, q_dot) == dmpfield::PinvStatus::kOk);
      ASSERT_BELOW((J * q_dot - v).norm(), 1e-6 * v.norm());
    }
    // Minimum-norm solution: q_dot lies in the row space of J, q_dot = J^T y.
    const Vector6 y = (J * J.transpose()).ldlt().solve(v);
    const Eigen::VectorXd minimum_norm = J.transpose() * y;
    ASSERT_NEAR((q_dot - minimum_norm).norm(), 0.0, 1e-6 * q_dot.norm());
  }
}

void null_space_projection_annihilated_by_j(void**) {
  const SerialChain chain = dmpfield::test::iiwa_chain();
  ChainData data(chain);
  dmpfield::DampedPinvWorkspace ws(7);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int sample = 0; sample < 10; ++sample) {
    const Matrix6X J = random_jacobian(chain, data, rng);
    Eigen::VectorXd z(7);
    for (int j = 0; j < 7; ++j) z[j] = uniform(rng);
    Eigen::VectorXd out(7);
    assert_true(dmpfield::damped_pinv_compute(J, 0.0, ws) == dmpfield::PinvStatus::kOk);
    assert_true(dmpfield::damped_pinv_null_space(ws, z, out) == dmpfield::PinvStatus::kOk);
    ASSERT_BELOW((J * out).norm(), 1e-10 * z.norm());
    ASSERT_BELOW(1e-3, out.norm());
    // Projector: applying it twice changes nothing.
    Eigen::VectorXd twice(7);
    dmpfield::damped_pinv_null_space(ws, out, twice);
    ASSERT_NEAR((twice - out).norm(), 0.0, 1e-10);
    // Damped: J N z = lambda^2 (J J^T + lambda^2 I)^-1 J z.
    const double damping = 1e-2;
    assert_true(dmpfield::damped_pinv_compute(J, damping, ws) == dmpfield::PinvStatus::kOk);
    dmpfield::damped_pinv_null_space(ws, z, out);
    const Eigen::Matrix<double, 6, 6> A =
        J * J.transpose() + damping * damping * Eigen::Matrix<double, 6, 6>::Identity();
    const Vector6 expected = damping * damping * A.ldlt().solve(J * z);
    ASSERT_NEAR((J * out - expected).norm(), 0.0, 1e-10);
    ASSERT_BELOW((J * out).norm(), 1e-2 * (J * z).norm());
  }
}

void damped_pinv_reports_bad_sizes(void**) {
  dmpfield::DampedPinvWorkspace ws(7);
  Eigen::VectorXd q_dot(7);
  assert_true(dmpfield::damped_pinv_apply(ws, Vector6::Ones(), q_dot) ==
              dmpfield::PinvStatus::kSingular);
  assert_true(dmpfield::damped_pinv_compute(Matrix6X::Zero(6, 6), 0.1, ws) ==
              dmpfield::PinvStatus::kSizeMismatch);
  assert_true(dmpfield::damped_pinv_compute(Matrix6X::Zero(6, 7), 0.0, ws) ==
              dmpfield::PinvStatus::kSingular);
  assert_true(dmpfield::damped_pinv_compute(Matrix6X::Zero(6, 7), 0.1, ws) ==
              dmpfield::PinvStatus::kOk);
  Eigen::VectorXd short_out(6);
  assert_true(dmpfield::damped_pinv_apply(ws, Vector6::Ones(), short_out) ==
              dmpfield::PinvStatus::kSizeMismatch);
  expect_throw<std::invalid_argument>([] { dmpfield::DampedPinvWorkspace bad(0); },
                                      {"num_joints = 0"});
}

}  // namespace

// clang-format off
DMPFIELD_TEST_CASES(
    ik_cases,
    cmocka_unit_test(ik_round_trips),
    cmocka_unit_test(ik_point_offset_round_trip),
    cmocka_unit_test(ik_unreachable_stays_within_limits),
    cmocka_unit_test(ik_options_validated),
    cmocka_unit_test(start_configurations_reach_start_pose),
    cmocka_unit_test(damped_pinv_inverts_well_conditioned),
    cmocka_unit_test(null_space_projection_annihilated_by_j),
    cmocka_unit_test(damped_pinv_reports_bad_sizes))
// clang-format on
