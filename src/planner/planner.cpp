#include "dmpfield/planner/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "dmpfield/dmp/quaternion.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/inverse_kinematics.hpp"
#include "dmpfield/kinematics/jacobian.hpp"

namespace dmpfield {

namespace {

[[noreturn]] void reject(const std::string& what) { throw std::invalid_argument(what); }

}  // namespace

Planner::Planner(const PlannerSettings& settings, PlannerDmp dmp, SerialChain chain,
                 const std::vector<Obstacle>& obstacles)
    : settings_(settings),
      chain_(std::move(chain)),
      data_(chain_),
      pinv_(chain_.num_joints()),
      frame_(chain_.tip_frame()),
      n_(chain_.num_joints()),
      dt_(1.0 / settings.rate),
      obstacles_(3, settings.clearance_radius),
      arm_(chain_, settings.arm_avoidance, ObstacleSet::kCapacity),
      pose_dmp_(std::move(dmp.pose)),
      dmp_(std::move(dmp.dmp)),
      time_scale_(dmp.time_scale),
      q_start_(Eigen::VectorXd::Zero(chain_.num_joints())),
      q_from_(Eigen::VectorXd::Zero(chain_.num_joints())),
      J_(6, chain_.num_joints()),
      null_motion_(chain_.num_joints()),
      joint_error_(chain_.num_joints()),
      blocked_(chain_.num_joints(), false),
      frozen_(chain_.num_joints(), false),
      task_velocity_(chain_.num_joints()) {
  switch (settings_.mode) {
    case ControlMode::kPose:
      if (!pose_dmp_ || dmp_) {
        reject("planner.mode pose needs a demonstration with a 3-D position and an orientation");
      }
      pose_rollout_ = std::make_unique<PoseDmpRollout>(*pose_dmp_, time_scale_);
      goal_position_ = pose_dmp_->position().demo_goal();
      goal_orientation_ = pose_dmp_->orientation().demo_goal();
      break;
    case ControlMode::kPosition:
      if (!dmp_ || pose_dmp_ || dmp_->dimensions() != 3) {
        reject("planner.mode position needs a demonstration with a 3-D position only");
      }
      rollout_ = std::make_unique<DiscreteDmpRollout>(*dmp_, time_scale_);
      goal_position_ = dmp_->demo_goal();
      break;
    case ControlMode::kJoint: {
      if (!dmp_ || pose_dmp_ || dmp_->dimensions() != n_) {
        std::ostringstream message;
        message << "planner.mode joint needs a demonstration of " << n_ << " joint positions, got "
                << (dmp_ ? dmp_->dimensions() : 0) << " dimensions";
        reject(message.str());
      }
      if (!obstacles.empty()) {
        reject("planner.mode joint: obstacles act on a Cartesian point, not on joints");
      }
      rollout_ = std::make_unique<DiscreteDmpRollout>(*dmp_, time_scale_);
      forward_kinematics(chain_, data_, dmp_->demo_goal());
      const Eigen::Isometry3d& X = frame_pose(data_, frame_);
      goal_position_ = X * settings_.tool_offset;
      goal_orientation_ = Eigen::Quaterniond(X.linear());
      q_start_ = dmp_->demo_start();
      for (int i = 0; i < n_; ++i) {
        const double q0 = q_start_[i], qg = dmp_->demo_goal()[i];
        for (double value : {q0, qg}) {
          if (value < chain_.lower_limits()[i] || value > chain_.upper_limits()[i]) {
            std::ostringstream message;
            message << "demo: joint " << i + 1 << " starts or ends at " << value
                    << " rad, outside its limits [" << chain_.lower_limits()[i] << ", "
                    << chain_.upper_limits()[i] << "]";
            reject(message.str());
          }
        }
      }
      break;
    }
  }
  if (dmp.path.rows() != dmp.times.size() || dmp.path.rows() < 1 ||
      dmp.path.cols() != (pose_dmp_ ? 3 : dmp_->dimensions())) {
    reject("PlannerDmp: the demonstrated path does not fit the DMP");
  }
  // The demonstrated path, for resuming part-way: DMP time = time_scale * demonstration time.
  demo_path_ = std::move(dmp.path);
  demo_times_ = time_scale_ * (dmp.times.array() - dmp.times[0]).matrix();
  for (const Obstacle& obstacle : obstacles) obstacles_.add_permanent(obstacle);
  timeout_ = settings_.timeout > 0.0 ? settings_.timeout : 3.0 * tau() + 10.0;
  if (settings_.start_configuration.size() != 0) {
    if (settings_.start_configuration.size() != n_) {
      std::ostringstream message;
      message << "planner.start_configuration has " << settings_.start_configuration.size()
              << " values, expected " << n_;
      reject(message.str());
    }
    compute_start_configuration(settings_.start_configuration);
    if (out_.state == PlannerState::kFault) reject(out_.fault);
  }
  out_.joint_velocity = Eigen::VectorXd::Zero(n_);
  out_.link_clearance = Eigen::VectorXd::Constant(chain_.num_frames(), INFINITY);
  if (dmp_) {
    initial_position_ = Eigen::VectorXd::Zero(dmp_->dimensions());
    initial_velocity_ = Eigen::VectorXd::Zero(dmp_->dimensions());
  }
}

double Planner::tau() const { return pose_rollout_ ? pose_rollout_->tau() : rollout_->tau(); }

void Planner::compute_start_configuration(const Eigen::Ref<const Eigen::VectorXd>& seed) {
  if (settings_.mode == ControlMode::kJoint) return;  // the demonstration's first sample
  Eigen::Isometry3d X_target = Eigen::Isometry3d::Identity();
  if (pose_dmp_) {
    X_target.translation() = pose_dmp_->position().demo_start();
    X_target.linear() = pose_dmp_->orientation().demo_start().toRotationMatrix();
  } else {
    forward_kinematics(chain_, data_, seed);
    X_target.linear() = frame_pose(data_, frame_).linear();
    X_target.translation() = dmp_->demo_start();
  }
  q_start_ = seed;
  IkOptions options;
  options.max_iterations = 500;
  options.position_only = settings_.mode == ControlMode::kPosition;
  const IkResult result =
      inverse_kinematics(chain_, data_, frame_, settings_.tool_offset, X_target, options, q_start_);
  if (!result.converged || !result.within_limits) {
    fault("the DMP's start pose has no inverse kinematics solution inside the joint limits");
  }
}

Status Planner::set_goal(const Eigen::Vector3d& position,
                         const std::optional<Eigen::Quaterniond>& orientation) {
  if (settings_.mode == ControlMode::kJoint || !position.allFinite()) {
    return Status::kInvalidArgument;
  }
  if (pose_rollout_) {
    const Eigen::Quaterniond q = orientation ? *orientation : goal_orientation_;
    if (pose_rollout_->set_goal(position, q) != Status::kOk) return Status::kInvalidArgument;
    goal_orientation_ = q.normalized();
  } else {
    if (orientation || rollout_->set_goal(position) != Status::kOk) {
      return Status::kInvalidArgument;
    }
  }
  goal_position_ = position;
  return Status::kOk;
}

void Planner::fault(const char* reason) {
  out_.state = PlannerState::kFault;
  out_.fault = reason;
  out_.joint_velocity.setZero();
}

void Planner::measure(const Eigen::Ref<const Eigen::VectorXd>& q) {
  forward_kinematics(chain_, data_, q);
  const Eigen::Isometry3d& X = frame_pose(data_, frame_);
  out_.measured_position = X * settings_.tool_offset;
  out_.measured_orientation = Eigen::Quaterniond(X.linear());
  out_.num_obstacles = obstacles_.size();
  out_.min_clearance =
      min_surface_distance(obstacles_.obstacles(), obstacles_.gathered(), out_.measured_position);
  arm_.measure(chain_, data_, obstacles_.obstacles(), obstacles_.gathered());
  out_.arm_clearance = arm_.clearance();
  out_.closest_link = arm_.closest_frame();
  out_.link_clearance = arm_.frame_clearance();
  out_.goal_position_error = (goal_position_ - out_.measured_position).norm();
  // Position mode has no orientation goal: NaN, "not controlled".
  out_.goal_orientation_error = settings_.mode == ControlMode::kPosition
                                    ? std::numeric_limits<double>::quiet_NaN()
                                    : angle_between(goal_orientation_, out_.measured_orientation);
}

const PlannerOutput& Planner::tick(const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& dq) {
  obstacles_.expire(clock_);
  obstacles_.gather(clock_);
  measure(q);
  out_.velocity_scaled = false;
  out_.limit_guarded = false;
  out_.arm_constraints = 0;
  out_.safety_override = false;
  if (out_.state == PlannerState::kHolding) {
    out_.fault = "";
    if (dmp_started_) {
      double distance = 0.0;
      resume_from_measured(q, nearest_demo_sample(q, &distance));
    } else {
      out_.state = PlannerState::kWaiting;
    }
  }
  if (out_.state == PlannerState::kWaiting) begin(q);
  switch (out_.state) {
    case PlannerState::kApproaching:
      approach(q, dq);
      break;
    case PlannerState::kRunning:
    case PlannerState::kDone:
      run(q, dq);
      break;
    case PlannerState::kWaiting:
    case PlannerState::kFault:
    case PlannerState::kHolding:
      out_.joint_velocity.setZero();
      break;
  }
  if (out_.state == PlannerState::kApproaching || out_.state == PlannerState::kRunning ||
      out_.state == PlannerState::kDone) {
    out_.flange_deviation = out_.state == PlannerState::kApproaching
                                ? 0.0
                                : (out_.desired_position - out_.measured_position).norm();
    if (settings_.arm_avoidance.enabled) avoid(q);
    limit_command(q);
  }
  clock_ += dt_;
  return out_;
}

const PlannerOutput& Planner::hold(const char* reason) {
  obstacles_.expire(clock_);
  if (out_.state == PlannerState::kApproaching || out_.state == PlannerState::kRunning ||
      out_.state == PlannerState::kDone) {
    out_.state = PlannerState::kHolding;
    out_.fault = reason;
  }
  out_.joint_velocity.setZero();
  out_.velocity_scaled = false;
  out_.limit_guarded = false;
  out_.arm_constraints = 0;
  out_.safety_override = false;
  clock_ += dt_;
  return out_;
}

int Planner::nearest_demo_sample(const Eigen::Ref<const Eigen::VectorXd>& q,
                                 double* distance) const {
  const bool joint = settings_.mode == ControlMode::kJoint;
  int nearest = 0;
  double best = INFINITY;
  for (int k = 0; k < demo_path_.rows(); ++k) {
    double d2 = 0.0;
    for (int d = 0; d < demo_path_.cols(); ++d) {
      const double e = demo_path_(k, d) - (joint ? q[d] : out_.measured_position[d]);
      d2 += e * e;
    }
    if (d2 < best) {
      best = d2;
      nearest = k;
    }
  }
  *distance = std::sqrt(best);
  return nearest;
}

void Planner::begin(const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (settings_.start == StartMode::kMeasured) {
    start_dmp(q);
    return;
  }
  double distance = 0.0;
  const int sample = nearest_demo_sample(q, &distance);
  if (demo_times_[sample] > 0.05 * tau() && distance <= settings_.reentry_distance) {
    resume_from_measured(q, sample);
    return;
  }
  if (settings_.start_configuration.size() == 0) compute_start_configuration(q);
  if (out_.state == PlannerState::kFault) return;
  q_from_ = q;
  double duration = 0.5;
  for (int i = 0; i < n_; ++i) {
    const double peak = settings_.approach_speed_fraction * chain_.velocity_limits()[i];
    duration = std::max(duration, 1.875 * std::fabs(q_start_[i] - q[i]) / peak);
  }
  approach_duration_ = duration;
  approach_time_ = 0.0;
  out_.state = PlannerState::kApproaching;
}

void Planner::resume_from_measured(const Eigen::Ref<const Eigen::VectorXd>& q, int sample) {
  const double t = demo_times_[sample];
  if (pose_rollout_) {
    pose_rollout_->resume(t, out_.measured_position, Eigen::Vector3d::Zero(),
                          out_.measured_orientation, Eigen::Vector3d::Zero());
  } else {
    // Buffers: an expression passed as an Eigen::Ref would allocate.
    if (settings_.mode == ControlMode::kPosition) {
      initial_position_ = out_.measured_position;
    } else {
      initial_position_ = q;
    }
    initial_velocity_.setZero();
    rollout_->resume(t, initial_position_, initial_velocity_);
  }
  settled_ticks_ = 0;
  dmp_started_ = true;
  out_.state = PlannerState::kRunning;
}

void Planner::approach(const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& dq) {
  approach_time_ += dt_;
  const double u = std::min(approach_time_ / approach_duration_, 1.0);
  const double s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
  const double ds = 30.0 * u * u * (1.0 - u) * (1.0 - u) / approach_duration_;
  joint_error_ = q_from_ + s * (q_start_ - q_from_) - q;
  out_.joint_velocity = ds * (q_start_ - q_from_) + settings_.kp_joint * joint_error_;
  if (u >= 1.0 && (q_start_ - q).cwiseAbs().maxCoeff() < settings_.approach_tolerance) {
    start_dmp(q);
    run(q, dq);
  } else if (approach_time_ > approach_duration_ + 10.0) {
    fault("the approach to the start configuration did not converge");
  }
}

void Planner::start_dmp(const Eigen::Ref<const Eigen::VectorXd>& q) {
  const bool measured = settings_.start == StartMode::kMeasured;
  if (pose_rollout_) {
    const PoseDmp& dmp = *pose_dmp_;
    if (measured) {
      pose_rollout_->reset(out_.measured_position, Eigen::Vector3d::Zero(),
                           out_.measured_orientation, Eigen::Vector3d::Zero());
    } else {
      pose_rollout_->reset(
          dmp.position().demo_start(), dmp.position().demo_start_velocity() / time_scale_,
          dmp.orientation().demo_start(), dmp.orientation().demo_start_velocity() / time_scale_);
    }
  } else {
    // Buffers for the initial state: an expression passed as an Eigen::Ref would allocate.
    if (!measured) {
      initial_position_ = dmp_->demo_start();
      initial_velocity_ = dmp_->demo_start_velocity() / time_scale_;
    } else if (settings_.mode == ControlMode::kPosition) {
      initial_position_ = out_.measured_position;
      initial_velocity_.setZero();
    } else {
      initial_position_ = q;
      initial_velocity_.setZero();
    }
    rollout_->reset(initial_position_, initial_velocity_);
  }
  dmp_started_ = true;
  out_.state = PlannerState::kRunning;
}

void Planner::run(const Eigen::Ref<const Eigen::VectorXd>& q,
                  const Eigen::Ref<const Eigen::VectorXd>& dq) {
  if (settings_.mode == ControlMode::kJoint) {
    rollout_->step(dt_);
    out_.phase = rollout_->phase();
    out_.time = rollout_->time();
    joint_error_ = rollout_->position() - q;
    out_.joint_velocity = rollout_->velocity() + settings_.kp_joint * joint_error_;
    forward_kinematics(chain_, data_, rollout_->position());
    const Eigen::Isometry3d& X = frame_pose(data_, frame_);
    out_.desired_position = X * settings_.tool_offset;
    out_.desired_orientation = Eigen::Quaterniond(X.linear());
    frame_jacobian(chain_, data_, frame_, settings_.tool_offset, J_);
    out_.desired_velocity.noalias() = J_ * rollout_->velocity();
  } else {
    const DiscreteDmpRollout& position = pose_rollout_ ? pose_rollout_->position() : *rollout_;
    couple(position);
    if (pose_rollout_) {
      pose_rollout_->step(dt_, out_.coupling);
      out_.phase = pose_rollout_->phase();
      out_.time = pose_rollout_->time();
      out_.desired_orientation = pose_rollout_->orientation().orientation();
      out_.desired_velocity.tail<3>() = pose_rollout_->orientation().angular_velocity();
    } else {
      rollout_->step(dt_, out_.coupling);
      out_.phase = rollout_->phase();
      out_.time = rollout_->time();
      out_.desired_orientation = out_.measured_orientation;
      out_.desired_velocity.tail<3>().setZero();
    }
    out_.desired_position = position.position();
    out_.desired_velocity.head<3>() = position.velocity();
    cartesian_command(q);
  }
  if (out_.state == PlannerState::kFault) return;
  const bool at_goal = out_.goal_position_error < settings_.goal_tolerance_position &&
                       (settings_.mode == ControlMode::kPosition ||
                        out_.goal_orientation_error < settings_.goal_tolerance_orientation);
  // At rest: the arm, and the DMP itself (so that it does not leave the goal afterwards).
  const bool at_rest = dq.size() == n_ && dq.cwiseAbs().maxCoeff() < settings_.rest_tolerance &&
                       out_.desired_velocity.cwiseAbs().maxCoeff() < settings_.rest_tolerance;
  settled_ticks_ = out_.time >= tau() && at_goal && at_rest ? settled_ticks_ + 1 : 0;
  if (out_.state == PlannerState::kRunning && settled_ticks_ * dt_ >= settings_.settle_time) {
    out_.state = PlannerState::kDone;
  } else if (out_.state == PlannerState::kRunning && out_.time > timeout_) {
    fault("timeout: the goal was not reached at rest");
  }
}

void Planner::couple(const DiscreteDmpRollout& position) {
  const DiscreteDmp& dmp = pose_dmp_ ? pose_dmp_->position() : *dmp_;
  const double gate =
      dmp.forcing().gate(pose_rollout_ ? pose_rollout_->phase() : rollout_->phase());
  const Obstacle* obstacles = obstacles_.field_obstacles();
  if (gate >= 1.0) {
    obstacle_coupling(obstacles, obstacles_.gathered(), position.position(), position.velocity(),
                      out_.coupling);
    return;
  }
  // After tau the static obstacles' field closes with the forcing gate: the DMP only converges to
  // its goal then, and the field would deflect that convergence back and forth (EQUATIONS.md,
  // "Motion that settles"). Moving obstacles keep their field.
  out_.coupling.setZero();
  static_coupling_.setZero();
  for (int k = 0; k < obstacles_.gathered(); ++k) {
    const bool moving = obstacles[k].velocity.squaredNorm() > 0.0;
    if (moving || gate > 0.0) {
      add_coupling(obstacles[k], position.position(), position.velocity(),
                   moving ? out_.coupling : static_coupling_);
    }
  }
  out_.coupling += gate * static_coupling_;
}

void Planner::cartesian_command(const Eigen::Ref<const Eigen::VectorXd>& q) {
  frame_jacobian(chain_, data_, frame_, settings_.tool_offset, J_);
  twist_.head<3>() =
      out_.desired_velocity.head<3>() +
      settings_.kp.head<3>().cwiseProduct(out_.desired_position - out_.measured_position);
  // e_o = sign(w) 2 vec(q_d * conj(q)) (EQUATIONS.md, report eq. 2.10).
  const Eigen::Quaterniond delta = out_.desired_orientation * out_.measured_orientation.conjugate();
  const double sign = delta.w() < 0.0 ? -1.0 : 1.0;
  twist_.tail<3>() = out_.desired_velocity.tail<3>() +
                     settings_.kp.tail<3>().cwiseProduct(2.0 * sign * delta.vec());
  if (settings_.mode == ControlMode::kPosition) {
    J_.bottomRows<3>().setZero();
    twist_.tail<3>().setZero();
  }
  // Secondary task: move the joints toward the middle of their ranges, in the null space, while
  // the DMP runs; faded out over 0.1 tau after tau, so that the arm comes to rest at the goal
  // instead of creeping on in its self-motion.
  const double fade = std::clamp((out_.time - tau()) / (0.1 * tau()), 0.0, 1.0);
  const double null_space_gain =
      settings_.null_space_gain * (1.0 - fade * fade * fade * (10.0 + fade * (-15.0 + 6.0 * fade)));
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
    if (damped_pinv_compute(J_, settings_.damping, pinv_) != PinvStatus::kOk ||
        damped_pinv_apply(pinv_, twist_, out_.joint_velocity) != PinvStatus::kOk) {
      fault("the Jacobian's damped pseudo-inverse failed");
      return;
    }
    damped_pinv_null_space(pinv_, joint_error_, null_motion_);
    out_.joint_velocity += null_motion_;
    bool changed = false;
    for (int i = 0; i < n_; ++i) {
      if (blocked_[i]) {
        out_.joint_velocity[i] = 0.0;
      } else if (pushes_into_limit(q, i, out_.joint_velocity[i])) {
        blocked_[i] = true;
        J_.col(i).setZero();
        joint_error_[i] = 0.0;
        changed = true;
      }
    }
    if (!changed) return;
    out_.limit_guarded = true;
  }
}

bool Planner::pushes_into_limit(const Eigen::Ref<const Eigen::VectorXd>& q, int joint,
                                double velocity) const {
  return (velocity > 0.0 &&
          q[joint] >= chain_.upper_limits()[joint] - settings_.joint_limit_margin) ||
         (velocity < 0.0 &&
          q[joint] <= chain_.lower_limits()[joint] + settings_.joint_limit_margin);
}

void Planner::avoid(const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (arm_.num_constraints() == 0) return;
  // The metric weighs the change of the flange's twist (Cartesian modes while the DMP runs);
  // in the approach and in joint mode, the change of the joint velocities.
  const bool cartesian =
      settings_.mode != ControlMode::kJoint &&
      (out_.state == PlannerState::kRunning || out_.state == PlannerState::kDone);
  for (int i = 0; i < n_; ++i) frozen_[i] = cartesian && blocked_[i];
  task_velocity_ = out_.joint_velocity;
  // A joint that the correction would push into its limit margin keeps its task velocity (or 0
  // when that pushes too): joint limits come before the links' distance.
  for (int pass = 0; pass <= n_; ++pass) {
    out_.joint_velocity = task_velocity_;
    out_.arm_constraints = arm_.enforce(cartesian ? &J_ : nullptr, frozen_, out_.joint_velocity);
    bool changed = false;
    for (int i = 0; i < n_; ++i) {
      if (!frozen_[i] && pushes_into_limit(q, i, out_.joint_velocity[i])) {
        frozen_[i] = true;
        if (pushes_into_limit(q, i, task_velocity_[i])) task_velocity_[i] = 0.0;
        changed = true;
      }
    }
    if (!changed) break;
  }
  out_.safety_override = out_.arm_constraints > 0;
}

void Planner::limit_command(const Eigen::Ref<const Eigen::VectorXd>& q) {
  Eigen::VectorXd& v = out_.joint_velocity;
  if (!v.allFinite()) {
    fault("a non-finite joint velocity was computed");
    return;
  }
  for (int i = 0; i < n_; ++i) {
    if (pushes_into_limit(q, i, v[i])) {
      v[i] = 0.0;
      out_.limit_guarded = true;
    }
  }
  double scale = 1.0;
  for (int i = 0; i < n_; ++i) {
    scale = std::max(
        scale, std::fabs(v[i]) / (settings_.velocity_limit_fraction * chain_.velocity_limits()[i]));
  }
  if (scale > 1.0) {
    v /= scale;
    out_.velocity_scaled = true;
  }
}

}  // namespace dmpfield
