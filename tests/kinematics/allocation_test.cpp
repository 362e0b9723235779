// SPDX-License-Identifier: BSD-3-Clause
// The per-tick kinematics (forward_kinematics, frame_jacobian, the damped pseudo-inverse) and the
// IK iteration allocate nothing, counted by tests/allocation_counter.hpp (malloc and, through it,
// operator new; the sanitizer's allocation hook under AddressSanitizer).
#include <cstddef>
#include <string>

#include "allocation_counter.hpp"
#include "kinematics/fixtures.hpp"
#include "test_support.hpp"

using dmpfield::test::allocations;

namespace {

void tick_allocates_nothing(void**) {
  const dmpfield::SerialChain chain = dmpfield::test::iiwa_chain();
  dmpfield::ChainData data(chain);
  dmpfield::DampedPinvWorkspace ws(chain.num_joints());
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, chain.num_joints());
  Eigen::VectorXd q = Eigen::VectorXd::Constant(chain.num_joints(), 0.3);
  Eigen::VectorXd q_dot(chain.num_joints());
  Eigen::VectorXd z = Eigen::VectorXd::Ones(chain.num_joints());
  Eigen::VectorXd n_z(chain.num_joints());
  const Eigen::Matrix<double, 6, 1> v = Eigen::Matrix<double, 6, 1>::Constant(0.1);
  const Eigen::Vector3d p_FP(0.0, 0.0, 0.05);

  const std::size_t before = allocations();
  for (int tick = 0; tick < 100; ++tick) {
    q[tick % chain.num_joints()] += 1e-3;
    dmpfield::forward_kinematics(chain, data, q);
    dmpfield::frame_jacobian(chain, data, chain.tip_frame(), p_FP, J);
    assert_true(dmpfield::damped_pinv_compute(J, 1e-2, ws) == dmpfield::PinvStatus::kOk);
    assert_true(dmpfield::damped_pinv_apply(ws, v, q_dot) == dmpfield::PinvStatus::kOk);
    assert_true(dmpfield::damped_pinv_null_space(ws, z, n_z) == dmpfield::PinvStatus::kOk);
  }
  assert_int_equal(allocations() - before, 0);
  ASSERT_BELOW(0.0, q_dot.norm());
}

void ik_allocates_nothing(void**) {
  const dmpfield::SerialChain chain = dmpfield::test::iiwa_chain();
  dmpfield::ChainData data(chain);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(chain.num_joints(), 0.4);
  dmpfield::forward_kinematics(chain, data, q);
  const Eigen::Isometry3d X_W_target = dmpfield::frame_pose(data, chain.tip_frame());
  q.array() -= 0.1;

  const std::size_t before = allocations();
  const dmpfield::IkResult result = dmpfield::inverse_kinematics(
      chain, data, chain.tip_frame(), Eigen::Vector3d::Zero(), X_W_target, {}, q);
  assert_int_equal(allocations() - before, 0);
  assert_true(result.converged);
}

// The counters see what the tests above claim is absent.
void counters_count(void**) {
  const std::size_t before = allocations();
  const Eigen::VectorXd on_heap = Eigen::VectorXd::Zero(64);
  assert_int_equal(allocations() - before, 1);
  const std::string text(100, 'x');
  assert_int_equal(allocations() - before, 2);
  ASSERT_NEAR(on_heap.sum() + static_cast<double>(text.size()), 100.0, 0.0);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(tick_allocates_nothing),
    cmocka_unit_test(ik_allocates_nothing),
    cmocka_unit_test(counters_count))
// clang-format on
