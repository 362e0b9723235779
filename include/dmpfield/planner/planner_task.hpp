// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The planner's task: what differs between the control modes (pose, position, joint; see
/// ControlMode). A task owns the learned DMP and its rollout, the goal, the start configuration
/// the approach moves to, and turns one DMP step into the desired motion of the control point
/// and a joint-velocity command. The Planner (planner.hpp) runs the states around it: waiting,
/// approach, resume, hold, done; the whole-arm avoidance and the limits on the command.
/// Frames: world = the chain's base; the control point is settings.tool_offset in the chain's
/// tip frame. Units: m, rad, s.
/// Real-time use: every buffer is sized at construction; the tick's calls (start, resume, step,
/// nearest_sample, set_goal) allocate nothing and never throw.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/coupling/obstacle_set.hpp"
#include "dmpfield/dmp/status.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"
#include "dmpfield/planner/planner_dmp.hpp"
#include "dmpfield/planner/planner_settings.hpp"

namespace dmpfield {

struct PlannerOutput;

/// True when `velocity` (rad/s) moves joint `joint` further into its limit margin (rad) at q.
/// Preconditions (not checked): 0 <= joint < num_joints(), q has N entries. No allocation.
inline bool pushes_into_limit(const SerialChain& chain, double margin,
                              const Eigen::Ref<const Eigen::VectorXd>& q, int joint,
                              double velocity) {
  return (velocity > 0.0 && q[joint] >= chain.upper_limits()[joint] - margin) ||
         (velocity < 0.0 && q[joint] <= chain.lower_limits()[joint] + margin);
}

/// The mode-specific part of the Planner (PoseTask, PositionTask, JointTask; make_planner_task).
/// Refers to the Planner's settings, chain and ChainData, which must outlive it.
class PlannerTask {
 public:
  virtual ~PlannerTask() = default;  ///< owned through std::unique_ptr<PlannerTask>
  /// Not copied: it refers to the Planner's settings, chain and workspace.
  PlannerTask(const PlannerTask&) = delete;
  PlannerTask& operator=(const PlannerTask&) = delete;  ///< not assigned either

  /// s, tau = time_scale * T of the DMP.
  virtual double tau() const = 0;

  /// The goal of the control point (m, world): the demonstration's, or the last set_goal's; in
  /// joint mode the control point's position at the demonstrated goal configuration.
  const Eigen::Vector3d& goal_position() const { return goal_position_; }
  /// The goal orientation of the control frame (unit quaternion, world), as goal_position();
  /// identity in position mode (not controlled).
  const Eigen::Quaterniond& goal_orientation() const { return goal_orientation_; }
  /// False in position mode: the orientation is not controlled (its goal error is NaN).
  bool controls_orientation() const { return controls_orientation_; }

  /// A new goal during the motion (report 1.3); see Planner::set_goal. The caller checks that
  /// the position is finite. kInvalidArgument changes nothing.
  virtual Status set_goal(const Eigen::Vector3d& position,
                          const std::optional<Eigen::Quaterniond>& orientation) = 0;

  /// rad (N): the joint configuration the approach moves to.
  const Eigen::VectorXd& start_configuration() const { return q_start_; }
  /// Solves start_configuration() by inverse kinematics of the DMP's start pose seeded by
  /// `seed` (N, rad; at most 500 iterations); the joint task's is the demonstration's first
  /// sample. False when there is no solution inside the joint limits.
  virtual bool solve_start_configuration(const Eigen::Ref<const Eigen::VectorXd>& seed) = 0;

  /// The demonstrated sample nearest to the arm, and its distance: to q (rad) in joint mode, to
  /// the measured control point (m, world) otherwise.
  int nearest_sample(const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Vector3d& measured_position, double* distance) const;
  /// s, the DMP time of demonstrated sample k (time_scale times the demonstration's, from 0).
  /// Precondition (not checked): 0 <= k < the number of samples.
  double sample_time(int k) const { return times_[k]; }

  /// Starts the DMP: at the demonstration's start state, or (`measured`) at rest at the measured
  /// pose of `out` (q in joint mode).
  virtual void start(bool measured, const Eigen::Ref<const Eigen::VectorXd>& q,
                     const PlannerOutput& out) = 0;
  /// Re-enters the DMP at DMP time t (s) with the measured pose of `out` (q in joint mode) at
  /// rest as its state, the goal kept.
  virtual void resume(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const PlannerOutput& out) = 0;

  /// One DMP step of dt (s) with the obstacle coupling, after the Planner measured the pose at
  /// q into `out` (and the chain's pose into the ChainData): writes out's phase, time, desired
  /// pose and twist, coupling, joint_velocity and limit_guarded. Returns a static fault text, or
  /// nullptr.
  virtual const char* step(double dt, const Eigen::Ref<const Eigen::VectorXd>& q,
                           const ObstacleSet& obstacles, PlannerOutput& out) = 0;

  /// True once the motion may settle and end (kDone): a discrete DMP from DMP time `time` (s)
  /// >= tau() on, a rhythmic one once it is stopping (stop()).
  virtual bool settling(double time) const { return time >= tau(); }
  /// s, the DMP time from which the null-space centring fades out (over 0.1 tau): tau() for a
  /// discrete DMP; a rhythmic one keeps it while it cycles (against the joints' drift).
  virtual double null_space_fade_start() const { return tau(); }
  /// The DMP time (s) at which the DMP was last started or resumed (the Planner sets it after
  /// start() and resume()): the null-space centring fades in over 0.1 tau from there, so that no
  /// start, hand-over from the approach or resume steps the command.
  void set_started_at(double time) { started_at_ = time; }
  /// Rhythmic tasks: ends the motion at the anchor at rest (see RhythmicTask::stop);
  /// kInvalidArgument for a discrete DMP (it ends at its goal). No allocation.
  virtual Status stop() { return Status::kInvalidArgument; }
  /// Rhythmic tasks: a new amplitude factor r >= 0 (1: the demonstration's), filtered;
  /// kInvalidArgument for a discrete DMP, a bad value or a stopping task. No allocation.
  virtual Status set_amplitude(double) { return Status::kInvalidArgument; }
  /// Rhythmic tasks: the cycles run since the DMP started (whole and partial); 0 otherwise.
  virtual double cycles() const { return 0.0; }
  /// True for a rhythmic task (RhythmicTask): no stall check, no default timeout.
  virtual bool rhythmic() const { return false; }

  /// After step(), for the whole-arm avoidance: the task Jacobian (6 x N, world) in whose twist
  /// the correction is measured (null: in joint velocities), and the joints step() took out of
  /// the task at their limits (N).
  virtual const Eigen::Matrix<double, 6, Eigen::Dynamic>* task_jacobian() const = 0;
  /// The joints step() took out of the task at their limits (N entries; always false in joint
  /// mode).
  const std::vector<bool>& blocked() const { return blocked_; }

 protected:
  /// `data` is the Planner's workspace for `chain` (both outlive the task). Copies the
  /// demonstrated path (allocates). Throws std::invalid_argument when dmp.path is empty or its
  /// rows do not match dmp.times.
  PlannerTask(const PlannerSettings& settings, const SerialChain& chain, ChainData& data,
              const PlannerDmp& dmp, bool controls_orientation);

  const PlannerSettings& settings_;  ///< the Planner's settings
  const SerialChain& chain_;         ///< the Planner's chain
  ChainData& data_;                  ///< the Planner's workspace for chain_
  const int frame_;                  ///< the control frame, the chain's tip
  const int n_;                      ///< N, the chain's joints
  const double time_scale_;          ///< tau = time_scale_ * T
  const bool controls_orientation_;  ///< see controls_orientation()
  Eigen::MatrixXd path_;             ///< demonstrated positions, one sample per row (joint mode: q)
  Eigen::VectorXd times_;            ///< their DMP times (s since the DMP start)
  Eigen::Vector3d goal_position_ = Eigen::Vector3d::Zero();  ///< see goal_position()
  /// See goal_orientation().
  Eigen::Quaterniond goal_orientation_ = Eigen::Quaterniond::Identity();
  Eigen::VectorXd q_start_;    ///< see start_configuration() (rad, N)
  std::vector<bool> blocked_;  ///< see blocked()
  double started_at_ = 0.0;    ///< see set_started_at() (s, DMP time)
};

/// The task of settings.mode for `dmp` (a RhythmicTask when dmp.rhythmic is set), on `chain` and
/// its workspace `data` (which, like `settings`, must outlive it). Throws std::invalid_argument
/// when the DMP does not fit the mode or the chain (its dimension; in joint mode the
/// demonstration's ends outside the joint limits). Allocates (construction only).
std::unique_ptr<PlannerTask> make_planner_task(const PlannerSettings& settings,
                                               const SerialChain& chain, ChainData& data,
                                               const PlannerDmp& dmp);

}  // namespace dmpfield
