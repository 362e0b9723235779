// SPDX-License-Identifier: BSD-3-Clause
// SerialChain from the project's iiwa 14 URDF: FK and Jacobian against docs/iiwa.md's sanity values
// and finite differences, URDF validation (the damped pseudo-inverse identities and IK round
// trips: kinematics_ik_test.cpp).
#include <random>
#include <stdexcept>
#include <string>

#include "iiwa_start.hpp"
#include "kinematics/fixtures.hpp"
#include "test_support.hpp"

using dmpfield::ChainData;
using dmpfield::SerialChain;
using dmpfield::test::assert_contains;
using dmpfield::test::expect_throw;
using dmpfield::test::rotation_log;
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

namespace {

constexpr double kPi = 3.141592653589793;

// Returns the error message of building a chain from xml, "" when it does not throw.
std::string rejection(const std::string& xml, const std::string& base, const std::string& tip) {
  try {
    SerialChain::from_urdf_string(xml, base, tip);
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "";
}

std::string two_link_urdf(const std::string& joint_type, const std::string& limit) {
  return "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>"
         "<joint name=\"j1\" type=\"" +
         joint_type + "\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/>" + limit +
         "</joint><joint name=\"j2\" type=\"revolute\"><parent link=\"a\"/><child link=\"c\"/>"
         "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/>"
         "</joint></robot>";
}

void iiwa14_urdf_parses(void**) {
  const SerialChain chain = dmpfield::test::iiwa_chain();
  assert_int_equal(chain.num_joints(), 7);
  assert_int_equal(chain.num_frames(), 9);
  assert_int_equal(chain.tip_frame(), chain.frame_index("iiwa_link_ee"));
  assert_int_equal(chain.frame_index("iiwa_link_0"), 0);
  assert_int_equal(chain.frame_index("world"), -1);
  assert_int_equal(chain.frame_index("no_such_link"), -1);
  for (int j = 0; j < 7; ++j) {
    assert_string_equal(chain.joint_names()[j].c_str(),
                        ("iiwa_joint_" + std::to_string(j + 1)).c_str());
    assert_int_equal(chain.joint_frame(j), j + 1);
    assert_int_equal(chain.frame_joint(j + 1), j);
    ASSERT_NEAR(chain.limits(j).lower, -chain.limits(j).upper, 0.0);
  }
  assert_int_equal(chain.frame_joint(8), -1);
  ASSERT_NEAR(chain.limits(0).upper, 170.0 * kPi / 180.0, 1e-5);
  ASSERT_NEAR(chain.limits(1).upper, 120.0 * kPi / 180.0, 1e-5);
  ASSERT_NEAR(chain.limits(6).upper, 175.0 * kPi / 180.0, 1e-5);
  ASSERT_NEAR(chain.limits(0).velocity, 85.0 * kPi / 180.0, 1e-5);
  ASSERT_NEAR(chain.limits(3).velocity, 75.0 * kPi / 180.0, 1e-5);
  ASSERT_NEAR(chain.limits(6).velocity, 135.0 * kPi / 180.0, 1e-5);
  ASSERT_NEAR(chain.limits(0).effort, 320.0, 0.0);
  ASSERT_NEAR(chain.limits(2).effort, 176.0, 0.0);
  ASSERT_NEAR(chain.limits(4).effort, 110.0, 0.0);
  ASSERT_NEAR(chain.limits(6).effort, 40.0, 0.0);
  ASSERT_NEAR(chain.upper_limits()[4], chain.limits(4).upper, 0.0);
}

void assert_pose_at_zero(const char* link, double z) {
  const SerialChain chain = dmpfield::test::iiwa_chain();
  ChainData data(chain);
  dmpfield::forward_kinematics(chain, data, Eigen::VectorXd::Zero(7));
  const Eigen::Isometry3d& X_WF = dmpfield::frame_pose(data, chain.frame_index(link));
  ASSERT_NEAR(X_WF.translation().x(), 0.0, 1e-12);
  ASSERT_NEAR(X_WF.translation().y(), 0.0, 1e-12);
  ASSERT_NEAR(X_WF.translation().z(), z, 1e-12);
  ASSERT_NEAR((X_WF.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
}

void fk_zero_link7(void**) { assert_pose_at_zero("iiwa_link_7", 1.261); }

void fk_zero_flange(void**) { assert_pose_at_zero("iiwa_link_ee", 1.306); }

void jacobian_zero_link7(void**) {
  const SerialChain chain = dmpfield::test::iiwa_chain();
  ChainData data(chain);
  dmpfield::forward_kinematics(chain, data, Eigen::VectorXd::Zero(7));
  Matrix6X J(6, 7);
  dmpfield::frame_jacobian(chain, data, chain.frame_index("iiwa_link_7"), Eigen::Vector3d::Zero(),
                           J);
  const double x_row[7] = {0, 0.901, 0, -0.481, 0, 0.081, 0};
  for (int j = 0; j < 7; ++j) {
    ASSERT_NEAR(J(0, j), x_row[j], 1e-12);
    ASSERT_NEAR(J(1, j), 0.0, 1e-12);
    ASSERT_NEAR(J(2, j), 0.0, 1e-12);
  }
}

void joint_axes_zero(void**) {
  const SerialChain chain = dmpfield::test::iiwa_chain();
  ChainData data(chain);
  dmpfield::forward_kinematics(chain, data, Eigen::VectorXd::Zero(7));
  Matrix6X J(6, 7);
  dmpfield::frame_jacobian(chain, data, chain.tip_frame(), Eigen::Vector3d::Zero(), J);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d expected[7] = {z, y, z, -y, z, y, z};
  for (int j = 0; j < 7; ++j) {
    const Eigen::Vector3d a_W = data.X_WF[chain.joint_frame(j)].linear() * chain.joint_axis(j);
    ASSERT_NEAR((a_W - expected[j]).norm(), 0.0, 1e-12);
    ASSERT_NEAR((J.col(j).tail<3>() - expected[j]).norm(), 0.0, 1e-12);
  }
}

void jacobian_matches_finite_differences(void**) {
  const SerialChain chain = dmpfield::test::iiwa_chain();
  ChainData data(chain);
  ChainData plus(chain);
  ChainData minus(chain);
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> offset(-0.1, 0.1);
  constexpr double kStep = 1e-5;
  Matrix6X J(6, 7);
  for (int sample = 0; sample < 20; ++sample) {
    const Eigen::VectorXd q = dmpfield::test::random_configuration(chain, rng);
    const int frame = 1 + sample % (chain.num_frames() - 1);
    const Eigen::Vector3d p_FP(offset(rng), offset(rng), offset(rng));
    dmpfield::forward_kinematics(chain, data, q);
    dmpfield::frame_jacobian(chain, data, frame, p_FP, J);
    for (int j = 0; j < 7; ++j) {
      Eigen::VectorXd q_plus = q;
      Eigen::VectorXd q_minus = q;
      q_plus[j] += kStep;
      q_minus[j] -= kStep;
      dmpfield::forward_kinematics(chain, plus, q_plus);
      dmpfield::forward_kinematics(chain, minus, q_minus);
      const Eigen::Isometry3d& X_plus = dmpfield::frame_pose(plus, frame);
      const Eigen::Isometry3d& X_minus = dmpfield::frame_pose(minus, frame);
      const Eigen::Vector3d v = (X_plus * p_FP - X_minus * p_FP) / (2.0 * kStep);
      const Eigen::Vector3d w =
          rotation_log(X_plus.linear() * X_minus.linear().transpose()) / (2.0 * kStep);
      ASSERT_NEAR((J.col(j).head<3>() - v).norm(), 0.0, 1e-6);
      ASSERT_NEAR((J.col(j).tail<3>() - w).norm(), 0.0, 1e-6);
    }
  }
}

void malformed_urdf_rejected(void**) {
  const std::string limit = "<limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/>";
  assert_string_equal(rejection(two_link_urdf("revolute", limit), "a", "b").c_str(), "");
  assert_contains(rejection("<robot", "a", "b"), "<urdf string>");
  assert_contains(rejection("this is not xml", "a", "b"), "could not parse");
  assert_contains(rejection(two_link_urdf("revolute", limit), "a", "x"), "tip link 'x' not found");
  assert_contains(rejection(two_link_urdf("revolute", limit), "x", "b"), "base link 'x' not found");
  assert_contains(rejection(two_link_urdf("revolute", limit), "b", "c"), "not a descendant");
  assert_contains(rejection(two_link_urdf("prismatic", limit), "a", "b"), "'j1' is prismatic");
  assert_contains(rejection(two_link_urdf("continuous", ""), "a", "b"), "'j1' is continuous");
  assert_contains(rejection(two_link_urdf("fixed", ""), "a", "b"), "no revolute joint");
  const std::string inverted = "<limit lower=\"1\" upper=\"-1\" velocity=\"1\" effort=\"1\"/>";
  assert_contains(rejection(two_link_urdf("revolute", inverted), "a", "b"), "lower < upper");
  const std::string slow = "<limit lower=\"-1\" upper=\"1\" velocity=\"0\" effort=\"1\"/>";
  assert_contains(rejection(two_link_urdf("revolute", slow), "a", "b"), "velocity = 0");
}

void missing_file_rejected(void**) {
  expect_throw<std::runtime_error>([] { SerialChain::from_urdf_file("/nonexistent/robot.urdf"); },
                                   {"/nonexistent/robot.urdf", "cannot open"});
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN_WITH(
    ik_cases,
    cmocka_unit_test(iiwa14_urdf_parses),
    cmocka_unit_test(fk_zero_link7),
    cmocka_unit_test(fk_zero_flange),
    cmocka_unit_test(jacobian_zero_link7),
    cmocka_unit_test(joint_axes_zero),
    cmocka_unit_test(jacobian_matches_finite_differences),
    cmocka_unit_test(malformed_urdf_rejected),
    cmocka_unit_test(missing_file_rejected))
// clang-format on
