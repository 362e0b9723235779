// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// 6-DOF DMP: a 3-D position DMP and a quaternion DMP on one phase (report 2.3).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/dmp/discrete_dmp.hpp"
#include "dmpfield/dmp/quaternion_dmp.hpp"

namespace dmpfield {

/// The learned 6-DOF model: a 3-D DiscreteDmp of the position (m) and a QuaternionDmp of the
/// orientation, both with tau = T. Constant after construction.
class PoseDmp {
 public:
  /// Learns both parts with the same parameters. The demonstrations must have 3 position dimensions
  /// and equal durations (to 1e-9 s); otherwise std::invalid_argument.
  PoseDmp(const DmpParameters& parameters, const Trajectory& position_demo,
          const OrientationTrajectory& orientation_demo);
  /// A model from its two learned parts (e.g. built from known weights): 3 position dimensions,
  /// equal durations (1e-9 s) and equal parameters; otherwise std::invalid_argument.
  PoseDmp(DiscreteDmp position, QuaternionDmp orientation);

  const DiscreteDmp& position() const { return position_; }           ///< the position part
  const QuaternionDmp& orientation() const { return orientation_; }   ///< the orientation part
  double demo_duration() const { return position_.demo_duration(); }  ///< T (s)

 private:
  DiscreteDmp position_;
  QuaternionDmp orientation_;
};

/// One rollout of a PoseDmp: both transformation systems are integrated at this rollout's phase.
class PoseDmpRollout {
 public:
  /// Both parts' rollouts with tau = time_scale * T (see DiscreteDmpRollout). The model must
  /// outlive the rollout. Throws std::invalid_argument when time_scale is not finite and > 0.
  explicit PoseDmpRollout(const PoseDmp& dmp, double time_scale = 1.0);

  /// Restarts both parts at phase 1 from the position p0 (m) with velocity v0 (m/s) and the
  /// orientation q0 with angular velocity omega0 (rad/s, world frame). kInvalidArgument, and no
  /// change to either part, when one part would reject its start.
  Status reset(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Quaterniond& q0,
               const Eigen::Vector3d& omega0);
  /// Re-enters both parts at DMP time t (s, >= 0) from the pose p0, q0 with velocities v0, omega0,
  /// keeping the goals (see DiscreteDmpRollout::resume); kInvalidArgument and no change when any
  /// value is bad.
  Status resume(double t, const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                const Eigen::Quaterniond& q0, const Eigen::Vector3d& omega0);
  /// New goals for both parts; kInvalidArgument and no change when either is rejected.
  Status set_goal(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation);
  /// tau = time_scale * T for both parts; kInvalidArgument when time_scale is not finite and > 0.
  Status set_time_scale(double time_scale);

  /// Advances both parts by dt; coupling_position (m/s^2 scaled as C in eq. 3.2) acts on the
  /// position DMP, coupling_orientation on the quaternion DMP. kInvalidArgument (and no change)
  /// when dt is not finite and > 0 or a coupling is not finite. slowdown is the phase stopping
  /// factor s of both parts (see DiscreteDmpRollout::step; kInvalidArgument outside
  /// [1, kMaxPhaseSlowdown]): s = 1 is bit-identical to no phase stopping. No allocation.
  Status step(double dt, const Eigen::Vector3d& coupling_position = Eigen::Vector3d::Zero(),
              const Eigen::Vector3d& coupling_orientation = Eigen::Vector3d::Zero(),
              double slowdown = 1.0);

  const DiscreteDmpRollout& position() const { return position_; }          ///< position part
  const QuaternionDmpRollout& orientation() const { return orientation_; }  ///< orientation part
  double phase() const { return x_; }                                       ///< x, shared
  double time() const { return t_; }              ///< s since reset (or resume's t)
  double tau() const { return position_.tau(); }  ///< s, time_scale * T

 private:
  const PoseDmp& dmp_;
  DiscreteDmpRollout position_;
  QuaternionDmpRollout orientation_;
  double x_ = 1.0;
  double t_ = 0.0;
  PhaseDecay decay_;               ///< exp(-alpha_x h / tau) of the last step's dt and tau
  BasisFunctions::Active active_;  ///< scratch: the shared activations of a sub-step
};

}  // namespace dmpfield
