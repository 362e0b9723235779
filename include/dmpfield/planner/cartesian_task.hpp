// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The planner's Cartesian tasks (planner_task.hpp): a DMP of the control point, coupled to the
/// obstacles' fields, tracked by resolved-rate control through the damped pseudo-inverse of the
/// chain's Jacobian, with joint centring in the null space (report 2.3, 2.9, 3.2; EQUATIONS.md
/// "6-DOF DMP and Cartesian velocity control"). PoseTask: a 6-DOF PoseDmp (ControlMode::kPose);
/// PositionTask: a 3-D DiscreteDmp, the orientation left free (ControlMode::kPosition).
/// The Jacobian and the pseudo-inverse live in the Planner's ChainData (J, pinv).
/// Real-time use: as PlannerTask; no allocation, no exception in the tick's calls.
#pragma once

#include <memory>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/dmp/discrete_dmp.hpp"
#include "dmpfield/dmp/pose_dmp.hpp"
#include "dmpfield/planner/planner_task.hpp"

namespace dmpfield {

/// What the pose and position tasks share: the coupling and the Cartesian command.
class CartesianTask : public PlannerTask {
 public:
  /// Inverse kinematics of start_pose(seed) for the control point (at most 500 iterations,
  /// position only in position mode), from `seed` (N, rad); true when it converged inside the
  /// joint limits. No allocation.
  bool solve_start_configuration(const Eigen::Ref<const Eigen::VectorXd>& seed) override;
  /// ChainData::J as the last step() left it (blocked columns zeroed; in position mode the
  /// angular rows).
  const Eigen::Matrix<double, 6, Eigen::Dynamic>* task_jacobian() const override {
    return &data_.J;
  }

 protected:
  /// As PlannerTask's constructor; sizes the command's buffers.
  CartesianTask(const PlannerSettings& settings, const SerialChain& chain, ChainData& data,
                const PlannerDmp& dmp, bool controls_orientation);

  /// The IK target of the DMP's start (world frame); `seed` (N, rad) as the IK's seed.
  virtual Eigen::Isometry3d start_pose(const Eigen::Ref<const Eigen::VectorXd>& seed) = 0;

  /// out.coupling for the position DMP's state: every obstacle's field while the forcing gate
  /// of `dmp` at `phase` is open; after that the moving obstacles' and the static ones' times
  /// the gate (EQUATIONS.md, "Motion that settles").
  void couple(const DiscreteDmp& dmp, double phase, const DiscreteDmpRollout& position,
              const ObstacleSet& obstacles, PlannerOutput& out);
  /// out.joint_velocity tracking out's desired pose and twist from the measured one at q, the
  /// null space centring the joints (faded out after tau), joints at their limit margin taken
  /// out of the task. Returns a fault text when the pseudo-inverse fails, else nullptr.
  const char* command(const Eigen::Ref<const Eigen::VectorXd>& q, PlannerOutput& out);

 private:
  Eigen::Matrix<double, 6, 1> twist_;
  Eigen::VectorXd null_motion_;
  Eigen::VectorXd joint_error_;
  Eigen::Vector3d static_coupling_ = Eigen::Vector3d::Zero();
};

/// ControlMode::kPose: the PoseDmp of the flange's position and orientation.
class PoseTask final : public CartesianTask {
 public:
  /// dmp.pose must be set (throws std::invalid_argument otherwise).
  PoseTask(const PlannerSettings& settings, const SerialChain& chain, ChainData& data,
           const PlannerDmp& dmp);

  double tau() const override { return rollout_->tau(); }  ///< s, of the PoseDmpRollout
  /// The new position and, when given, orientation (normalised; else the current goal's) of the
  /// PoseDmpRollout. kInvalidArgument, and no change, when the rollout rejects them.
  Status set_goal(const Eigen::Vector3d& position,
                  const std::optional<Eigen::Quaterniond>& orientation) override;
  /// Resets the rollout at the demonstration's start (velocities divided by time_scale), or
  /// (`measured`) at rest at out's measured position and orientation. q is not used.
  void start(bool measured, const Eigen::Ref<const Eigen::VectorXd>& q,
             const PlannerOutput& out) override;
  /// Re-enters the rollout at DMP time t (s) at rest at out's measured pose.
  void resume(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
              const PlannerOutput& out) override;
  /// Couples the position DMP, steps the pose rollout by dt (s), writes the desired pose and
  /// twist [v; w] (m/s, rad/s, world) and the command (command()).
  const char* step(double dt, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const ObstacleSet& obstacles, PlannerOutput& out) override;

 private:
  Eigen::Isometry3d start_pose(const Eigen::Ref<const Eigen::VectorXd>& seed) override;

  std::shared_ptr<const PoseDmp> dmp_;
  std::unique_ptr<PoseDmpRollout> rollout_;
};

/// ControlMode::kPosition: a 3-D DiscreteDmp of the control point; the orientation is left to
/// the null space (the Jacobian's angular rows are zeroed).
class PositionTask final : public CartesianTask {
 public:
  /// dmp.dmp must be set and 3-D (throws std::invalid_argument otherwise).
  PositionTask(const PlannerSettings& settings, const SerialChain& chain, ChainData& data,
               const PlannerDmp& dmp);

  double tau() const override { return rollout_->tau(); }  ///< s, of the DiscreteDmpRollout
  /// The new position of the DiscreteDmpRollout. kInvalidArgument, and no change, when an
  /// orientation is given (position mode controls none) or the rollout rejects the position.
  Status set_goal(const Eigen::Vector3d& position,
                  const std::optional<Eigen::Quaterniond>& orientation) override;
  /// Resets the rollout at the demonstration's start (velocity divided by time_scale), or
  /// (`measured`) at rest at out's measured position. q is not used.
  void start(bool measured, const Eigen::Ref<const Eigen::VectorXd>& q,
             const PlannerOutput& out) override;
  /// Re-enters the rollout at DMP time t (s) at rest at out's measured position.
  void resume(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
              const PlannerOutput& out) override;
  /// Couples the DMP, steps it by dt (s), writes the desired position and velocity (m, m/s,
  /// world; the desired orientation is the measured one, the angular velocity 0) and the command.
  const char* step(double dt, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const ObstacleSet& obstacles, PlannerOutput& out) override;

 private:
  Eigen::Isometry3d start_pose(const Eigen::Ref<const Eigen::VectorXd>& seed) override;

  std::shared_ptr<const DiscreteDmp> dmp_;
  std::unique_ptr<DiscreteDmpRollout> rollout_;
  Eigen::VectorXd initial_position_;  // buffers: an expression passed as an Eigen::Ref allocates
  Eigen::VectorXd initial_velocity_;
};

}  // namespace dmpfield
