// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The planner's rhythmic task (planner_task.hpp): a RhythmicDmp of the control point's position
/// (Ijspeert et al. 2013; EQUATIONS.md, "Rhythmic DMPs" and "The planner's rhythmic task") cycling
/// around its anchor, coupled to the obstacles' fields with the anchor as the goal, and tracked
/// by the Cartesian command of CartesianTask. In pose mode the orientation is held (the
/// demonstration's first orientation, else the flange's at the start configuration); in position
/// mode it is left to the null space. The approach goes to the anchor, where the cycles start
/// with the amplitude rising from 0. The motion ends by stop() (planner.cycles, or the caller):
/// the amplitude is filtered to 0, so that the DMP converges to its anchor, smoothly and at rest.
/// Real-time use: as PlannerTask; no allocation, no exception in the tick's calls.
#pragma once

#include <memory>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/dmp/rhythmic_dmp.hpp"
#include "dmpfield/planner/cartesian_task.hpp"

namespace dmpfield {

/// A rhythmic DMP in ControlMode::kPose (orientation held) or kPosition (orientation free).
class RhythmicTask final : public CartesianTask {
 public:
  /// dmp.rhythmic must be set and 3-D, the mode pose or position (throws std::invalid_argument
  /// otherwise). The rollout starts with dmp.amplitude and dmp.anchor.
  RhythmicTask(const PlannerSettings& settings, const SerialChain& chain, ChainData& data,
               const PlannerDmp& dmp);

  double tau() const override { return rollout_->tau(); }  ///< s, period / (2 pi), scaled
  /// A new anchor (m, world), reached through the rollout's critically damped filter (no step).
  /// kInvalidArgument, and no change, with an orientation (the held one stays) or a position the
  /// rollout rejects.
  Status set_goal(const Eigen::Vector3d& position,
                  const std::optional<Eigen::Quaterniond>& orientation) override;
  /// Resets the rollout at phase 0 at rest at out's measured position (after the approach: the
  /// anchor; with planner.start measured: where the arm is), the amplitude rising from 0 and the
  /// anchor moving from there to their targets through the rollout's filters, so that the motion
  /// grows without a step in the acceleration. q is not used.
  void start(bool measured, const Eigen::Ref<const Eigen::VectorXd>& q,
             const PlannerOutput& out) override;
  /// Re-enters the rollout at rest at out's measured position, at the phase of DMP time t, at
  /// the amplitude's target (as discrete DMPs resume at rest: a step in the acceleration).
  void resume(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
              const PlannerOutput& out) override;
  /// Couples the DMP (the anchor as the goal), steps it by dt (s), writes the desired pose and
  /// twist and the command; out.phase is the phase as a fraction of the cycle, [0, 1). Starts the
  /// stop once planner.cycles cycles have run.
  const char* step(double dt, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const ObstacleSet& obstacles, PlannerOutput& out) override;

  bool settling(double) const override { return stopping_; }  ///< once stopping
  /// The rollout's time of the stop; +infinity while cycling.
  double null_space_fade_start() const override;
  /// The amplitude's target becomes 0 (filtered: no step), so that the DMP converges to its
  /// anchor; the Planner reports kDone once the arm is there at rest. Repeated calls change
  /// nothing. kOk.
  Status stop() override;
  /// A new amplitude factor (finite, >= 0), filtered. kInvalidArgument once stopping.
  Status set_amplitude(double amplitude) override;
  double cycles() const override { return cycle_base_ + rollout_->cycles(); }
  bool rhythmic() const override { return true; }
  bool stopping() const { return stopping_; }  ///< stop() was called (or the cycles ran)
  const RhythmicDmpRollout& rollout() const { return *rollout_; }  ///< the DMP's state

 private:
  Eigen::Isometry3d start_pose(const Eigen::Ref<const Eigen::VectorXd>& seed) override;
  void hold(const Eigen::Quaterniond& orientation);

  std::shared_ptr<const RhythmicDmp> dmp_;
  std::unique_ptr<RhythmicDmpRollout> rollout_;
  std::optional<Eigen::Quaterniond> demo_orientation_;  // the held one, if demonstrated
  bool held_ = false;                                   // goal_orientation_ is the held one
  double amplitude_ = 1.0;  // the amplitude's target while cycling (set_amplitude)
  bool stopping_ = false;
  double stop_time_ = 0.0;            // s, the rollout's time at the stop
  double cycle_base_ = 0.0;           // cycles before the rollout's last reset
  Eigen::VectorXd initial_position_;  // buffers: an expression passed as an Eigen::Ref allocates
  Eigen::VectorXd initial_velocity_;
  Eigen::VectorXd anchor_target_;  // buffer: the anchor's target across a start
};

}  // namespace dmpfield
