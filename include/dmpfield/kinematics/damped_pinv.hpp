// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Damped least-squares pseudo-inverse of a 6 x N Jacobian (Nakamura & Hanafusa 1986; Wampler
/// 1986), for the per-tick resolved-rate step q_dot = J^+ v + (I - J^+ J) z of a redundant arm.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace dmpfield {

/// Outcome of the damped_pinv_* calls.
enum class PinvStatus {
  kOk,  ///< done
  /// J J^T + damping^2 I not positive definite (damping 0 at a singularity), or an apply or
  /// null-space call without a successful damped_pinv_compute before it
  kSingular,
  kSizeMismatch,  ///< J, v, z or the output do not have the workspace's N columns / rows
};

/// Workspace sized for N joints at construction; holds J and the Cholesky factor of
/// A = J J^T + damping^2 I between damped_pinv_compute and the apply calls.
struct DampedPinvWorkspace {
  /// J (6 x N) zero, not ready. Allocates (here only); throws std::invalid_argument when
  /// num_joints < 1.
  explicit DampedPinvWorkspace(int num_joints);

  Eigen::Matrix<double, 6, Eigen::Dynamic> J;   ///< copy of the last J given to damped_pinv_compute
  Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt;  ///< Cholesky factor of A (6 x 6, fixed size)
  bool ready = false;                           ///< true after a successful damped_pinv_compute
};

/// Factorizes A = J J^T + damping^2 I (6 x 6) for J (6 x N); damping >= 0 in the units of J's
/// singular values. kSizeMismatch when J does not have N columns, kSingular when A is not
/// positive definite; ws.ready tells whether the apply calls may follow. No allocation.
PinvStatus damped_pinv_compute(const Eigen::Ref<const Eigen::Matrix<double, 6, Eigen::Dynamic>>& J,
                               double damping, DampedPinvWorkspace& ws);

/// q_dot = J^+ v = J^T A^-1 v (size N) for the J of the last damped_pinv_compute (v in the
/// units and frame of J's rows). kSingular (q_dot untouched) unless ws.ready, kSizeMismatch
/// when q_dot does not have N entries. No allocation.
PinvStatus damped_pinv_apply(const DampedPinvWorkspace& ws,
                             const Eigen::Ref<const Eigen::Matrix<double, 6, 1>>& v,
                             Eigen::Ref<Eigen::VectorXd> q_dot);

/// out = (I - J^+ J) z (size N), the projection of z on the (damped) null space of J:
/// J out = damping^2 A^-1 J z, 0 for damping 0. out may alias z. kSingular (out untouched)
/// unless ws.ready, kSizeMismatch when z or out does not have N entries. No allocation.
PinvStatus damped_pinv_null_space(const DampedPinvWorkspace& ws,
                                  const Eigen::Ref<const Eigen::VectorXd>& z,
                                  Eigen::Ref<Eigen::VectorXd> out);

}  // namespace dmpfield
