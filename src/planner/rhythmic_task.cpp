// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/planner/rhythmic_task.hpp"

#include <cmath>
#include <stdexcept>

#include "dmpfield/coupling/obstacle_field.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/planner/planner.hpp"

namespace dmpfield {
namespace {
constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
}  // namespace

RhythmicTask::RhythmicTask(const PlannerSettings& settings, const SerialChain& chain,
                           ChainData& data, const PlannerDmp& dmp)
    : CartesianTask(settings, chain, data, dmp, settings.mode == ControlMode::kPose),
      dmp_(dmp.rhythmic),
      demo_orientation_(dmp.held_orientation) {
  if (!dmp_ || dmp.pose || dmp.dmp || dmp_->dimensions() != 3 || dmp.path.cols() != 3 ||
      settings.mode == ControlMode::kJoint) {
    throw std::invalid_argument(
        "a rhythmic planner task needs a 3-D position DMP in planner.mode pose or position");
  }
  rollout_ = std::make_unique<RhythmicDmpRollout>(*dmp_, time_scale_);
  if (dmp.anchor.size() != 0 && rollout_->set_anchor(dmp.anchor) != Status::kOk) {
    throw std::invalid_argument("rhythmic anchor: expected 3 finite numbers (m, world frame)");
  }
  if (rollout_->set_amplitude(dmp.amplitude) != Status::kOk) {
    throw std::invalid_argument("rhythmic amplitude: expected a finite number >= 0");
  }
  amplitude_ = dmp.amplitude;
  goal_position_ = rollout_->anchor_target();
  if (demo_orientation_) hold(*demo_orientation_);
  initial_position_ = Eigen::VectorXd::Zero(3);
  initial_velocity_ = Eigen::VectorXd::Zero(3);
  anchor_target_ = Eigen::VectorXd::Zero(3);
}

void RhythmicTask::hold(const Eigen::Quaterniond& orientation) {
  if (!controls_orientation_) return;
  goal_orientation_ = orientation.normalized();
  held_ = true;
}

Eigen::Isometry3d RhythmicTask::start_pose(const Eigen::Ref<const Eigen::VectorXd>& seed) {
  Eigen::Isometry3d X_target = Eigen::Isometry3d::Identity();
  if (!demo_orientation_) {
    // No demonstrated orientation: the flange's at the seed (planner.start_configuration, or the
    // measured q) is held.
    forward_kinematics(chain_, data_, seed);
    hold(Eigen::Quaterniond(frame_pose(data_, frame_).linear()));
    X_target.linear() = frame_pose(data_, frame_).linear();
  } else {
    X_target.linear() = demo_orientation_->toRotationMatrix();
  }
  X_target.translation() = goal_position_;  // the anchor: the cycles start there
  return X_target;
}

Status RhythmicTask::set_goal(const Eigen::Vector3d& position,
                              const std::optional<Eigen::Quaterniond>& orientation) {
  if (orientation || rollout_->set_anchor(position) != Status::kOk) {
    return Status::kInvalidArgument;
  }
  goal_position_ = position;
  return Status::kOk;
}

void RhythmicTask::start(bool, const Eigen::Ref<const Eigen::VectorXd>&, const PlannerOutput& out) {
  // At rest at the measured pose (the anchor after the approach), the amplitude rising from 0
  // through its filter: the oscillation grows smoothly, from zero acceleration (EQUATIONS.md,
  // "The planner's rhythmic task"). A start at the demonstration's first sample at rest would
  // accelerate at alpha_z dy_demo / tau at once (19 m/s^2 for the wiping circle).
  initial_position_ = out.measured_position;
  initial_velocity_.setZero();
  if (!held_) hold(out.measured_orientation);
  cycle_base_ = 0.0;
  // The anchor likewise moves from the start to its target through its filter (planner.start
  // measured: the arm may be far from it; after the approach they nearly coincide).
  anchor_target_ = rollout_->anchor_target();
  rollout_->set_anchor(initial_position_);
  rollout_->set_amplitude(0.0);
  rollout_->reset(initial_position_, initial_velocity_, 0.0);
  rollout_->set_anchor(anchor_target_);
  if (!stopping_) rollout_->set_amplitude(amplitude_);
  stop_time_ = 0.0;
}

void RhythmicTask::resume(double t, const Eigen::Ref<const Eigen::VectorXd>&,
                          const PlannerOutput& out) {
  cycle_base_ += rollout_->cycles();
  initial_position_ = out.measured_position;
  initial_velocity_.setZero();
  if (!held_) hold(out.measured_orientation);
  rollout_->reset(initial_position_, initial_velocity_, std::fmod(t / rollout_->tau(), kTwoPi));
  stop_time_ = 0.0;  // the rollout's clock restarted; a stop goes on converging from here
}

const char* RhythmicTask::step(double dt, const Eigen::Ref<const Eigen::VectorXd>& q,
                               const ObstacleSet& obstacles, PlannerOutput& out) {
  // The coupling of every method, with the anchor in use as the goal (EQUATIONS.md, "The
  // planner's rhythmic task"); the field never closes: the motion does not settle while cycling.
  obstacle_coupling(obstacles.field_obstacles(), obstacles.gathered(), rollout_->position(),
                    rollout_->velocity(), out.coupling, rollout_->anchor());
  out.phase_slowdown = 1.0;
  if (rollout_->step(dt, out.coupling) != Status::kOk) {
    return "the rhythmic DMP's step failed (a non-finite coupling)";
  }
  if (settings_.cycles > 0 && !stopping_ && cycles() >= settings_.cycles) stop();
  out.phase = rollout_->phase() / kTwoPi;
  out.time = rollout_->time();
  out.desired_position = rollout_->position();
  out.desired_velocity.head<3>() = rollout_->velocity();
  out.desired_velocity.tail<3>().setZero();
  out.desired_orientation = controls_orientation_ ? goal_orientation_ : out.measured_orientation;
  return command(q, out);
}

double RhythmicTask::null_space_fade_start() const { return stopping_ ? stop_time_ : INFINITY; }

Status RhythmicTask::stop() {
  if (stopping_) return Status::kOk;
  stopping_ = true;
  stop_time_ = rollout_->time();
  return rollout_->set_amplitude(0.0);
}

Status RhythmicTask::set_amplitude(double amplitude) {
  if (stopping_ || rollout_->set_amplitude(amplitude) != Status::kOk) {
    return Status::kInvalidArgument;
  }
  amplitude_ = amplitude;
  return Status::kOk;
}

}  // namespace dmpfield
