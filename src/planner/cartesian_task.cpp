// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/planner/cartesian_task.hpp"

#include <algorithm>
#include <stdexcept>

#include "dmpfield/dmp/canonical_system.hpp"
#include "dmpfield/dmp/quaternion.hpp"
#include "dmpfield/kinematics/damped_pinv.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/inverse_kinematics.hpp"
#include "dmpfield/kinematics/jacobian.hpp"
#include "dmpfield/planner/planner.hpp"

namespace dmpfield {

CartesianTask::CartesianTask(const PlannerSettings& settings, const SerialChain& chain,
                             ChainData& data, const PlannerDmp& dmp, bool controls_orientation)
    : PlannerTask(settings, chain, data, dmp, controls_orientation),
      null_motion_(chain.num_joints()),
      joint_error_(chain.num_joints()) {}

bool CartesianTask::solve_start_configuration(const Eigen::Ref<const Eigen::VectorXd>& seed) {
  const Eigen::Isometry3d X_target = start_pose(seed);
  q_start_ = seed;
  IkOptions options;
  options.max_iterations = 500;
  options.position_only = !controls_orientation_;
  const IkResult result =
      inverse_kinematics(chain_, data_, frame_, settings_.tool_offset, X_target, options, q_start_);
  return result.converged && result.within_limits;
}

void CartesianTask::couple(const DiscreteDmp& dmp, double phase, const DiscreteDmpRollout& position,
                           const ObstacleSet& set, PlannerOutput& out) {
  // After a stall or a blocked goal the field holds the DMP off the obstacle whatever the gate:
  // the gate's closing would let it pass through (PlannerOutput::field_held).
  const double gate = out.field_held ? 1.0 : dmp.forcing().gate(phase);
  const Obstacle* obstacles = set.field_obstacles();
  if (gate >= 1.0) {
    obstacle_coupling(obstacles, set.gathered(), position.position(), position.velocity(),
                      out.coupling, position.goal());
    return;
  }
  // After tau the static obstacles' field closes with the forcing gate: the DMP only converges to
  // its goal then, and the field would deflect that convergence back and forth (EQUATIONS.md,
  // "Motion that settles"). Moving obstacles keep their field.
  out.coupling.setZero();
  static_coupling_.setZero();
  for (int k = 0; k < set.gathered(); ++k) {
    const bool moving = obstacles[k].velocity.squaredNorm() > 0.0;
    // The modulation obstacles act as one modulation per group, below.
    if (obstacles[k].field == FieldType::kModulation) continue;
    if (moving || gate > 0.0) {
      add_coupling(obstacles[k], position.position(), position.velocity(),
                   moving ? out.coupling : static_coupling_);
    }
  }
  add_modulation(obstacles, set.gathered(), position.position(), position.velocity(), out.coupling,
                 ObstacleMotion::kMoving, position.goal());
  if (gate > 0.0) {
    add_modulation(obstacles, set.gathered(), position.position(), position.velocity(),
                   static_coupling_, ObstacleMotion::kStill, position.goal());
  }
  out.coupling += gate * static_coupling_;
}

const char* CartesianTask::command(const Eigen::Ref<const Eigen::VectorXd>& q, PlannerOutput& out) {
  Eigen::Matrix<double, 6, Eigen::Dynamic>& J = data_.J;
  frame_jacobian(chain_, data_, frame_, settings_.tool_offset, J);
  twist_.head<3>() =
      out.desired_velocity.head<3>() +
      settings_.kp.head<3>().cwiseProduct(out.desired_position - out.measured_position);
  // e_o = sign(w) 2 vec(q_d * conj(q)) (EQUATIONS.md, report eq. 2.10).
  const Eigen::Quaterniond delta = out.desired_orientation * out.measured_orientation.conjugate();
  const double sign = delta.w() < 0.0 ? -1.0 : 1.0;
  twist_.tail<3>() = out.desired_velocity.tail<3>() +
                     settings_.kp.tail<3>().cwiseProduct(2.0 * sign * delta.vec());
  if (!controls_orientation_) {
    J.bottomRows<3>().setZero();
    twist_.tail<3>().setZero();
  }
  // Secondary task: move the joints toward the middle of their ranges, in the null space, while
  // the DMP runs; faded in over 0.1 tau from the DMP's start or resume (no step in the command
  // there), and out over 0.1 tau after tau (a rhythmic task: after its stop), so that the arm
  // comes to rest at the goal instead of creeping on in its self-motion. Both fades are the
  // quintic smoothstep.
  const double tau = this->tau();
  const auto smoothstep = [](double u) { return u * u * u * (10.0 + u * (-15.0 + 6.0 * u)); };
  const double fade_in = smoothstep(std::clamp((out.time - started_at_) / (0.1 * tau), 0.0, 1.0));
  const double fade = std::clamp((out.time - null_space_fade_start()) / (0.1 * tau), 0.0, 1.0);
  const double null_space_gain = settings_.null_space_gain * fade_in * (1.0 - smoothstep(fade));
  for (int i = 0; i < n_; ++i) {
    const double middle = 0.5 * (chain_.upper_limits()[i] + chain_.lower_limits()[i]);
    const double half_range = 0.5 * (chain_.upper_limits()[i] - chain_.lower_limits()[i]);
    joint_error_[i] = -null_space_gain * (q[i] - middle) / half_range;
  }
  // A joint at its limit margin that the solution would push further is removed from the task
  // (its Jacobian column zeroed, its velocity 0) and the rest solve again, so the remaining joints
  // keep tracking the twist instead of the command being cut.
  for (int i = 0; i < n_; ++i) blocked_[i] = false;
  for (int pass = 0; pass <= n_; ++pass) {
    if (damped_pinv_compute(J, settings_.damping, data_.pinv) != PinvStatus::kOk ||
        damped_pinv_apply(data_.pinv, twist_, out.joint_velocity) != PinvStatus::kOk) {
      return "the Jacobian's damped pseudo-inverse failed";
    }
    damped_pinv_null_space(data_.pinv, joint_error_, null_motion_);
    out.joint_velocity += null_motion_;
    bool changed = false;
    for (int i = 0; i < n_; ++i) {
      if (blocked_[i]) {
        out.joint_velocity[i] = 0.0;
      } else if (pushes_into_limit(chain_, settings_.joint_limit_margin, q, i,
                                   out.joint_velocity[i])) {
        blocked_[i] = true;
        J.col(i).setZero();
        joint_error_[i] = 0.0;
        changed = true;
      }
    }
    if (!changed) return nullptr;
    out.limit_guarded = true;
  }
  return nullptr;
}

// --- pose ---------------------------------------------------------------------------------

PoseTask::PoseTask(const PlannerSettings& settings, const SerialChain& chain, ChainData& data,
                   const PlannerDmp& dmp)
    : CartesianTask(settings, chain, data, dmp, true), dmp_(dmp.pose) {
  if (!dmp_ || dmp.dmp || dmp.path.cols() != 3) {
    throw std::invalid_argument(
        "planner.mode pose needs a demonstration with a 3-D position and an orientation");
  }
  rollout_ = std::make_unique<PoseDmpRollout>(*dmp_, time_scale_);
  goal_position_ = dmp_->position().demo_goal();
  goal_orientation_ = dmp_->orientation().demo_goal();
}

Eigen::Isometry3d PoseTask::start_pose(const Eigen::Ref<const Eigen::VectorXd>&) {
  Eigen::Isometry3d X_target = Eigen::Isometry3d::Identity();
  X_target.translation() = dmp_->position().demo_start();
  X_target.linear() = dmp_->orientation().demo_start().toRotationMatrix();
  return X_target;
}

Status PoseTask::set_goal(const Eigen::Vector3d& position,
                          const std::optional<Eigen::Quaterniond>& orientation) {
  const Eigen::Quaterniond q = orientation ? *orientation : goal_orientation_;
  if (rollout_->set_goal(position, q) != Status::kOk) return Status::kInvalidArgument;
  goal_orientation_ = q.normalized();
  goal_position_ = position;
  return Status::kOk;
}

void PoseTask::start(bool measured, const Eigen::Ref<const Eigen::VectorXd>&,
                     const PlannerOutput& out) {
  const PoseDmp& dmp = *dmp_;
  if (measured) {
    rollout_->reset(out.measured_position, Eigen::Vector3d::Zero(), out.measured_orientation,
                    Eigen::Vector3d::Zero());
  } else {
    rollout_->reset(dmp.position().demo_start(), dmp.position().demo_start_velocity() / time_scale_,
                    dmp.orientation().demo_start(),
                    dmp.orientation().demo_start_velocity() / time_scale_);
  }
}

void PoseTask::resume(double t, const Eigen::Ref<const Eigen::VectorXd>&,
                      const PlannerOutput& out) {
  rollout_->resume(t, out.measured_position, Eigen::Vector3d::Zero(), out.measured_orientation,
                   Eigen::Vector3d::Zero());
}

const char* PoseTask::step(double dt, const Eigen::Ref<const Eigen::VectorXd>& q,
                           const ObstacleSet& obstacles, PlannerOutput& out) {
  const DiscreteDmpRollout& position = rollout_->position();
  couple(dmp_->position(), rollout_->phase(), position, obstacles, out);
  // Phase stopping: the error of the measured pose (this tick's) to the DMP's (before its step).
  const PhaseStoppingSettings& stop = settings_.phase_stopping;
  const double angle =
      stop.orientation_gain == 0.0
          ? 0.0
          : angle_between(out.measured_orientation, rollout_->orientation().orientation());
  out.phase_slowdown =
      phase_slowdown(stop.orientation_gain, angle * angle,
                     phase_slowdown(stop.position_gain,
                                    (out.measured_position - position.position()).squaredNorm()));
  rollout_->step(dt, out.coupling, Eigen::Vector3d::Zero(), out.phase_slowdown);
  out.phase = rollout_->phase();
  out.time = rollout_->time();
  out.desired_orientation = rollout_->orientation().orientation();
  out.desired_velocity.tail<3>() = rollout_->orientation().angular_velocity();
  out.desired_position = position.position();
  out.desired_velocity.head<3>() = position.velocity();
  return command(q, out);
}

// --- position -----------------------------------------------------------------------------

PositionTask::PositionTask(const PlannerSettings& settings, const SerialChain& chain,
                           ChainData& data, const PlannerDmp& dmp)
    : CartesianTask(settings, chain, data, dmp, false), dmp_(dmp.dmp) {
  if (!dmp_ || dmp.pose || dmp_->dimensions() != 3 || dmp.path.cols() != 3) {
    throw std::invalid_argument(
        "planner.mode position needs a demonstration with a 3-D position only");
  }
  rollout_ = std::make_unique<DiscreteDmpRollout>(*dmp_, time_scale_);
  goal_position_ = dmp_->demo_goal();
  initial_position_ = Eigen::VectorXd::Zero(3);
  initial_velocity_ = Eigen::VectorXd::Zero(3);
}

Eigen::Isometry3d PositionTask::start_pose(const Eigen::Ref<const Eigen::VectorXd>& seed) {
  Eigen::Isometry3d X_target = Eigen::Isometry3d::Identity();
  forward_kinematics(chain_, data_, seed);
  X_target.linear() = frame_pose(data_, frame_).linear();
  X_target.translation() = dmp_->demo_start();
  return X_target;
}

Status PositionTask::set_goal(const Eigen::Vector3d& position,
                              const std::optional<Eigen::Quaterniond>& orientation) {
  if (orientation || rollout_->set_goal(position) != Status::kOk) {
    return Status::kInvalidArgument;
  }
  goal_position_ = position;
  return Status::kOk;
}

void PositionTask::start(bool measured, const Eigen::Ref<const Eigen::VectorXd>&,
                         const PlannerOutput& out) {
  // Buffers for the initial state: an expression passed as an Eigen::Ref would allocate.
  if (measured) {
    initial_position_ = out.measured_position;
    initial_velocity_.setZero();
  } else {
    initial_position_ = dmp_->demo_start();
    initial_velocity_ = dmp_->demo_start_velocity() / time_scale_;
  }
  rollout_->reset(initial_position_, initial_velocity_);
}

void PositionTask::resume(double t, const Eigen::Ref<const Eigen::VectorXd>&,
                          const PlannerOutput& out) {
  initial_position_ = out.measured_position;
  initial_velocity_.setZero();
  rollout_->resume(t, initial_position_, initial_velocity_);
}

const char* PositionTask::step(double dt, const Eigen::Ref<const Eigen::VectorXd>& q,
                               const ObstacleSet& obstacles, PlannerOutput& out) {
  couple(*dmp_, rollout_->phase(), *rollout_, obstacles, out);
  out.phase_slowdown = phase_slowdown(settings_.phase_stopping.position_gain,
                                      (out.measured_position - rollout_->position()).squaredNorm());
  rollout_->step(dt, out.coupling, out.phase_slowdown);
  out.phase = rollout_->phase();
  out.time = rollout_->time();
  out.desired_orientation = out.measured_orientation;
  out.desired_velocity.tail<3>().setZero();
  out.desired_position = rollout_->position();
  out.desired_velocity.head<3>() = rollout_->velocity();
  return command(q, out);
}

}  // namespace dmpfield
