// SerialChain from the project's iiwa 14 URDF: FK and Jacobian against docs/iiwa.md's sanity values
// and finite differences, the damped pseudo-inverse identities, IK round trips, URDF validation.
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
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

namespace {

constexpr double kPi = 3.141592653589793;

Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd angle_axis(R);
  return angle_axis.angle() * angle_axis.axis();
}

// The report's 6-DOF start pose (docs/iiwa.md) for the flange.
Eigen::Isometry3d start_pose() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0.4, -0.2, 0.8);
  X.linear() = Eigen::Quaterniond(0.68512454, -0.17494102, 0.68512454, -0.17494102)
                   .normalized()
                   .toRotationMatrix();
  return X;
}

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

void assert_contains(const std::string& text, const std::string& part) {
  if (text.find(part) == std::string::npos) {
    std::fprintf(stderr, "message '%s' does not contain '%s'\n", text.c_str(), part.c_str());
    fail();
  }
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
  bool thrown = false;
  try {
    options.validate();
  } catch (const std::invalid_argument& error) {
    assert_contains(error.what(), "max_iterations = 0");
    thrown = true;
  }
  assert_true(thrown);
  options = {};
  options.tolerance_position = -1.0;
  thrown = false;
  try {
    options.validate();
  } catch (const std::invalid_argument& error) {
    assert_contains(error.what(), "tolerance_position");
    thrown = true;
  }
  assert_true(thrown);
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
  bool thrown = false;
  try {
    dmpfield::DampedPinvWorkspace bad(0);
  } catch (const std::invalid_argument& error) {
    assert_contains(error.what(), "num_joints = 0");
    thrown = true;
  }
  assert_true(thrown);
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
  bool thrown = false;
  try {
    SerialChain::from_urdf_file("/nonexistent/robot.urdf");
  } catch (const std::runtime_error& error) {
    assert_contains(error.what(), "/nonexistent/robot.urdf");
    assert_contains(error.what(), "cannot open");
    thrown = true;
  }
  assert_true(thrown);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(iiwa14_urdf_parses),
    cmocka_unit_test(fk_zero_link7),
    cmocka_unit_test(fk_zero_flange),
    cmocka_unit_test(jacobian_zero_link7),
    cmocka_unit_test(joint_axes_zero),
    cmocka_unit_test(jacobian_matches_finite_differences),
    cmocka_unit_test(ik_round_trips),
    cmocka_unit_test(ik_point_offset_round_trip),
    cmocka_unit_test(ik_unreachable_stays_within_limits),
    cmocka_unit_test(ik_options_validated),
    cmocka_unit_test(start_configurations_reach_start_pose),
    cmocka_unit_test(damped_pinv_inverts_well_conditioned),
    cmocka_unit_test(null_space_projection_annihilated_by_j),
    cmocka_unit_test(damped_pinv_reports_bad_sizes),
    cmocka_unit_test(malformed_urdf_rejected),
    cmocka_unit_test(missing_file_rejected))
// clang-format on
