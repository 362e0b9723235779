// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/planner/planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "dmpfield/dmp/quaternion.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/planner/planner_task.hpp"

namespace dmpfield {

Planner::Planner(const PlannerSettings& settings, PlannerDmp dmp, SerialChain chain,
                 const std::vector<Obstacle>& obstacles)
    : settings_(settings),
      chain_(std::move(chain)),
      data_(chain_),
      frame_(chain_.tip_frame()),
      n_(chain_.num_joints()),
      dt_(1.0 / settings.rate),
      obstacles_(3, settings.clearance_radius),
      arm_(chain_, settings.arm_avoidance, ObstacleSet::kCapacity),
      task_(make_planner_task(settings_, chain_, data_, dmp)),
      approach_(chain_.num_joints()),
      detour_edge_profile_(chain_.num_joints()),
      frozen_(chain_.num_joints(), false),
      task_velocity_(chain_.num_joints()) {
  if (settings_.mode == ControlMode::kJoint && !obstacles.empty()) {
    throw std::invalid_argument(
        "planner.mode joint: obstacles act on a Cartesian point, not on joints");
  }
  for (const Obstacle& obstacle : obstacles) obstacles_.add_permanent(obstacle);
  // The modulation field acts on tau dz/dt: every obstacle's modulation_tau is this DMP's tau
  // (configured, live and defaults alike: obstacle_t does not carry it).
  obstacles_.set_modulation_tau(tau());
  // A rhythmic DMP runs until its cycles or a stop: no default timeout.
  timeout_ = settings_.timeout > 0.0 ? settings_.timeout
             : task_->rhythmic()     ? INFINITY
                                     : 3.0 * tau() + 10.0;
  if (settings_.start_configuration.size() != 0) {
    if (settings_.start_configuration.size() != n_) {
      std::ostringstream message;
      message << "planner.start_configuration has " << settings_.start_configuration.size()
              << " values, expected " << n_;
      throw std::invalid_argument(message.str());
    }
    solve_start_configuration(settings_.start_configuration);
    if (out_.state == PlannerState::kFault) throw std::invalid_argument(out_.fault);
  }
  // No stall check for a rhythmic DMP: it circles its anchor and makes no progress toward it.
  if (settings_.mode != ControlMode::kJoint && !task_->rhythmic() && dmp.path.rows() > 0 &&
      dmp.path.cols() == 3) {
    // The stall check's thresholds, relative to the demonstration where not set.
    const double d = (dmp.path.row(dmp.path.rows() - 1) - dmp.path.row(0)).norm();
    const double T = tau();
    ProgressSettings p;
    p.stall_speed = std::isnan(settings_.stall_speed) ? 0.02 * d / T : settings_.stall_speed;
    p.stall_time = std::isnan(settings_.stall_time) ? 0.1 * T : settings_.stall_time;
    p.goal_tolerance = std::isnan(settings_.stall_goal_tolerance)
                           ? std::max(0.01 * d, settings_.goal_tolerance_position)
                           : settings_.stall_goal_tolerance;
    if (!(p.stall_speed > 0.0)) p.stall_speed = 1e-3;  // a demonstration that does not move
    progress_.emplace(p, 3);
    arm_progress_.emplace(p, 3);
    stall_goal_tolerance_ = p.goal_tolerance;
    stall_radius_ = p.stall_speed * p.stall_time;
    stall_time_ = p.stall_time;
    stall_exit_ = std::max(10.0 * p.stall_speed * p.stall_time, p.goal_tolerance);
  }
  // The detour needs the 6-D task's goal pose, the links' capsules and the stall check.
  if (settings_.arm_detour.enabled && settings_.mode == ControlMode::kPose &&
      settings_.arm_avoidance.enabled && progress_) {
    detour_planner_ = std::make_unique<ArmDetour>(
        chain_, settings_.arm_detour, settings_.arm_avoidance.safety_distance,
        settings_.tool_offset, settings_.joint_limit_margin);
    detour_request_.q = Eigen::VectorXd::Zero(n_);
    detour_request_.obstacles.reserve(ObstacleSet::kCapacity);
    detour_path_ = Eigen::MatrixXd::Zero(n_, kMaxDetourPoints);
  }
  out_.joint_velocity = Eigen::VectorXd::Zero(n_);
  out_.link_clearance = Eigen::VectorXd::Constant(chain_.num_frames(), INFINITY);
  if (settings_.mode == ControlMode::kPose && settings_.arm_avoidance.enabled) {
    // A frame is rigid with the tip when no revolute joint lies between them; its capsules move
    // to the tip frame through the transform at any configuration (here q = 0).
    forward_kinematics(chain_, data_, Eigen::VectorXd::Zero(n_));
    const Eigen::Isometry3d X_TW = frame_pose(data_, frame_).inverse();
    for (const LinkCapsule& capsule : chain_.capsules()) {
      bool rigid = true;
      for (int f = capsule.frame + 1; f <= frame_; ++f) rigid = rigid && chain_.frame_joint(f) < 0;
      // A frame that no joint moves at all (the base) cannot be rigid with a moving tip.
      bool moved = false;
      for (int f = 1; f <= capsule.frame; ++f) moved = moved || chain_.frame_joint(f) >= 0;
      if (!rigid || !moved) continue;
      const Eigen::Isometry3d X_TF = X_TW * frame_pose(data_, capsule.frame);
      LinkCapsule in_tip = capsule;
      in_tip.a = X_TF * capsule.a;
      in_tip.b = X_TF * capsule.b;
      tip_body_.push_back(in_tip);
      tip_body_reach_ =
          std::max({tip_body_reach_, (in_tip.a - settings_.tool_offset).norm() + capsule.radius,
                    (in_tip.b - settings_.tool_offset).norm() + capsule.radius});
    }
  }
}

Planner::~Planner() = default;

double Planner::tau() const { return task_->tau(); }

const Eigen::VectorXd& Planner::start_configuration() const { return task_->start_configuration(); }

void Planner::solve_start_configuration(const Eigen::Ref<const Eigen::VectorXd>& seed) {
  if (!task_->solve_start_configuration(seed)) {
    fault("the DMP's start pose has no inverse kinematics solution inside the joint limits");
  }
}

Status Planner::set_goal(const Eigen::Vector3d& position,
                         const std::optional<Eigen::Quaterniond>& orientation) {
  if (!position.allFinite()) return Status::kInvalidArgument;
  const Status status = task_->set_goal(position, orientation);
  if (status == Status::kOk) forget_detours();  // they went to the old goal pose
  return status;
}

Status Planner::stop() { return task_->stop(); }

Status Planner::set_amplitude(double amplitude) { return task_->set_amplitude(amplitude); }

double Planner::cycles() const { return task_->cycles(); }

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
  out_.goal_position_error = (task_->goal_position() - out_.measured_position).norm();
  // Position mode has no orientation goal: NaN, "not controlled".
  out_.goal_orientation_error =
      task_->controls_orientation()
          ? angle_between(task_->goal_orientation(), out_.measured_orientation)
          : std::numeric_limits<double>::quiet_NaN();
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
      resume_from_measured(q, task_->nearest_sample(q, out_.measured_position, &distance));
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
    case PlannerState::kStalled:
    case PlannerState::kGoalBlocked:
      run(q, dq);
      break;
    case PlannerState::kWaiting:
    case PlannerState::kFault:
    case PlannerState::kHolding:
      out_.joint_velocity.setZero();
      break;
  }
  if (out_.state == PlannerState::kApproaching || out_.state == PlannerState::kRunning ||
      out_.state == PlannerState::kDone || out_.state == PlannerState::kStalled ||
      out_.state == PlannerState::kGoalBlocked) {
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
      out_.state == PlannerState::kDone || out_.state == PlannerState::kStalled ||
      out_.state == PlannerState::kGoalBlocked) {
    out_.state = PlannerState::kHolding;
    out_.fault = reason;
  }
  clear_detour();  // the motion resumes from the measured pose, never along an old path
  out_.joint_velocity.setZero();
  out_.velocity_scaled = false;
  out_.limit_guarded = false;
  out_.arm_constraints = 0;
  out_.safety_override = false;
  clock_ += dt_;
  return out_;
}

void Planner::begin(const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (settings_.start == StartMode::kMeasured) {
    start_dmp(q);
    return;
  }
  double distance = 0.0;
  const int sample = task_->nearest_sample(q, out_.measured_position, &distance);
  if (task_->sample_time(sample) > 0.05 * tau() && distance <= settings_.reentry_distance) {
    resume_from_measured(q, sample);
    return;
  }
  if (settings_.start_configuration.size() == 0) solve_start_configuration(q);
  if (out_.state == PlannerState::kFault) return;
  approach_.plan(q, task_->start_configuration(), chain_.velocity_limits(),
                 settings_.approach_speed_fraction);
  out_.state = PlannerState::kApproaching;
}

void Planner::resume_from_measured(const Eigen::Ref<const Eigen::VectorXd>& q, int sample) {
  task_->resume(task_->sample_time(sample), q, out_);
  task_->set_started_at(task_->sample_time(sample));
  out_.phase_slowdown = 1.0;
  run_time_ = task_->sample_time(sample);
  settled_ticks_ = 0;
  out_.field_held = false;
  restart_progress();
  forget_detours();
  dmp_started_ = true;
  out_.state = PlannerState::kRunning;
}

void Planner::approach(const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& dq) {
  switch (approach_.step(dt_, q, settings_.kp_joint, settings_.approach_tolerance,
                         out_.joint_velocity)) {
    case ApproachProfile::Progress::kArrived:
      start_dmp(q);
      run(q, dq);
      break;
    case ApproachProfile::Progress::kTimedOut:
      fault("the approach to the start configuration did not converge");
      break;
    case ApproachProfile::Progress::kMoving:
      break;
  }
}

void Planner::start_dmp(const Eigen::Ref<const Eigen::VectorXd>& q) {
  task_->start(settings_.start == StartMode::kMeasured, q, out_);
  task_->set_started_at(0.0);
  out_.phase_slowdown = 1.0;
  run_time_ = 0.0;
  out_.field_held = false;
  restart_progress();
  forget_detours();
  dmp_started_ = true;
  out_.state = PlannerState::kRunning;
}

void Planner::run(const Eigen::Ref<const Eigen::VectorXd>& q,
                  const Eigen::Ref<const Eigen::VectorXd>& dq) {
  if (const char* reason = task_->step(dt_, q, obstacles_, out_)) {
    fault(reason);
    return;
  }
  run_time_ += dt_;  // the DMP time without phase stopping, to the last bit
  if (detour_points_ > 0) {
    // The detour commands the joints; the DMP waits at its goal. Its time does not count toward
    // the timeout, like a stall's.
    follow_detour(q);
    paused_time_ += dt_;
    settled_ticks_ = 0;
    return;
  }
  const bool at_goal = out_.goal_position_error < settings_.goal_tolerance_position &&
                       (!task_->controls_orientation() ||
                        out_.goal_orientation_error < settings_.goal_tolerance_orientation);
  // At rest: the arm, and the DMP itself (so that it does not leave the goal afterwards).
  const bool at_rest = dq.size() == n_ && dq.cwiseAbs().maxCoeff() < settings_.rest_tolerance &&
                       out_.desired_velocity.cwiseAbs().maxCoeff() < settings_.rest_tolerance;
  settled_ticks_ = task_->settling(out_.time) && at_goal && at_rest ? settled_ticks_ + 1 : 0;
  check_progress(q);
  if (out_.state == PlannerState::kStalled || out_.state == PlannerState::kGoalBlocked) {
    paused_time_ += dt_;
  } else if (out_.state == PlannerState::kRunning &&
             settled_ticks_ * dt_ >= settings_.settle_time) {
    out_.state = PlannerState::kDone;
  } else if (out_.state == PlannerState::kRunning && run_time_ - paused_time_ > timeout_) {
    fault("timeout: the goal was not reached at rest");
  }
}

void Planner::restart_progress() {
  if (progress_) progress_->restart();
  if (arm_progress_) arm_progress_->restart();
  arm_stall_ = false;
  arm_best_distance_ = INFINITY;
  arm_progress_time_ = run_time_;
}

bool Planner::arm_without_progress(const Eigen::Vector3d& goal) {
  const double distance = (out_.measured_position - goal).norm();
  const bool waiting = (out_.desired_position - goal).norm() <= stall_goal_tolerance_;
  if (!waiting || distance <= stall_goal_tolerance_ ||
      distance < arm_best_distance_ - stall_radius_) {
    arm_best_distance_ = distance;
    arm_progress_time_ = run_time_;
    return false;
  }
  return run_time_ - arm_progress_time_ >= stall_time_;
}

int Planner::gathered_id(int k) const {
  for (int slot = 0; slot < ObstacleSet::kCapacity; ++slot) {
    if (obstacles_.active(slot) && k-- == 0) return obstacles_.id(slot);
  }
  return 0;
}

void Planner::check_progress(const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (!progress_ || out_.state == PlannerState::kDone) return;
  const Obstacle* obstacles = obstacles_.field_obstacles();
  const int count = obstacles_.gathered();
  const Eigen::Vector3d& goal = task_->goal_position();
  // The goal inside an obstacle (its radius plus clearance_radius), or the goal pose too near one:
  // at once. Checked at every tick while the goal is blocked; found free, again only once the goal
  // or the obstacles moved.
  const Eigen::Vector4d& orientation = task_->goal_orientation().coeffs();
  if (!goal_free_ || goal_free_revision_ != obstacles_.revision() || goal_free_position_ != goal ||
      goal_free_orientation_ != orientation) {
    goal_free_ = false;
    const int blocking = nearest_obstacle(obstacles, count, goal);
    const double depth = blocking >= 0 ? -surface_distance(obstacles[blocking], goal) : 0.0;
    if (depth > 0.0 || goal_pose_blocked(out_.state != PlannerState::kGoalBlocked)) {
      if (out_.state != PlannerState::kGoalBlocked) {
        if (depth > 0.0) {
          std::snprintf(reason_, sizeof(reason_), "goal inside obstacle %d, %.3f m deep",
                        gathered_id(blocking), depth);
        }
        out_.state = PlannerState::kGoalBlocked;
        out_.fault = reason_;
        out_.field_held = true;
      }
      return;
    }
    goal_free_ = true;
    goal_free_revision_ = obstacles_.revision();
    goal_free_position_ = goal;
    goal_free_orientation_ = orientation;
  }
  if (out_.state == PlannerState::kGoalBlocked) {
    out_.state = PlannerState::kRunning;
    out_.fault = "";
    restart_progress();
  }
  if (out_.state == PlannerState::kStalled) {
    // The arm's stall asks for its detour as soon as the DMP waits at its goal.
    if (arm_stall_ && !detour_pending_) request_detour(q);
    // Goes on by itself once the DMP (the arm, for the arm's stall) makes progress again (the
    // obstacle moved or was removed): its goal distance below the stall's by stall_exit_ (the
    // wobble of a DMP held by a field is no progress), or within the goal tolerance.
    const Eigen::Vector3d& at = arm_stall_ ? out_.measured_position : out_.desired_position;
    const double distance = (at - goal).norm();
    if (distance < stall_goal_distance_ - stall_exit_ || distance <= stall_goal_tolerance_) {
      out_.state = PlannerState::kRunning;
      out_.fault = "";
      restart_progress();
    }
    return;
  }
  // On the real time of the run: a DMP that phase stopping holds (an arm that cannot follow)
  // stalls like one an obstacle holds, and is reported.
  // The monitors only track progress: the goal check is above, and the nearest obstacle is looked
  // up below when the DMP stalls (no obstacles passed: no distances per tick).
  progress_->update(run_time_, out_.desired_position, goal, nullptr, 0);
  arm_progress_->update(run_time_, out_.measured_position, goal, nullptr, 0);
  if (!progress_->stalled()) {
    // The DMP moves on or has arrived, the arm does not follow: held by its avoidance (a link at
    // the safety distance of a sphere) or by a joint limit. Reported as the DMP's stall is, and
    // it goes on by itself in the same way, on the arm's goal distance. Held: the arm's control
    // point slow (arm_progress_), or, while the DMP waits at its goal, no nearer to it by
    // stall_speed stall_time in stall_time (an arm that slides along an obstacle without
    // getting closer).
    const bool slow = arm_progress_->stalled();
    if (!slow && !arm_without_progress(goal)) return;
    const double goal_distance =
        slow ? arm_progress_->stall().goal_distance : (out_.measured_position - goal).norm();
    if (out_.closest_link >= 0 && std::isfinite(out_.arm_clearance)) {
      std::snprintf(reason_, sizeof(reason_),
                    "stalled %.2f m from the goal, the arm held: link %d at %.3f m from an "
                    "obstacle",
                    goal_distance, out_.closest_link, out_.arm_clearance);
    } else {
      std::snprintf(reason_, sizeof(reason_), "stalled %.2f m from the goal, the arm held",
                    goal_distance);
    }
    out_.state = PlannerState::kStalled;
    out_.fault = reason_;
    arm_stall_ = true;
    stall_goal_distance_ = goal_distance;
    request_detour(q);
    return;
  }
  arm_stall_ = false;
  const OutcomeReport& r = progress_->stall();
  const int nearest = nearest_obstacle(obstacles, count, out_.desired_position);
  if (nearest >= 0) {
    // The clearance to the true surface (the field's obstacles carry clearance_radius).
    std::snprintf(reason_, sizeof(reason_), "stalled %.2f m from the goal, obstacle %d at %.2f m",
                  r.goal_distance, gathered_id(nearest),
                  surface_distance(obstacles_.obstacles()[nearest], out_.desired_position));
  } else {
    std::snprintf(reason_, sizeof(reason_), "stalled %.2f m from the goal, no obstacle",
                  r.goal_distance);
  }
  out_.state = PlannerState::kStalled;
  out_.fault = reason_;
  out_.field_held = true;
  stall_goal_distance_ = r.goal_distance;
}

bool Planner::goal_pose_blocked(bool describe) {
  if (tip_body_.empty()) return false;
  // The body may end up to the goal tolerances away from the goal pose: a translation by e_p and a
  // rotation by e_r move none of its points further than e_p + reach e_r, nor change its
  // distances by more. Blocked only when no pose within them keeps safety_distance.
  const double margin = settings_.arm_avoidance.safety_distance -
                        settings_.goal_tolerance_position -
                        tip_body_reach_ * settings_.goal_tolerance_orientation;
  const Eigen::Matrix3d R = task_->goal_orientation().toRotationMatrix();
  const Eigen::Vector3d p = task_->goal_position() - R * settings_.tool_offset;
  const Obstacle* obstacles = obstacles_.obstacles();  // true sizes, as the arm avoidance's
  double nearest = INFINITY;
  int link = -1;
  int obstacle = -1;
  for (int k = 0; k < obstacles_.gathered(); ++k) {
    const Shape shape = obstacle_shape(obstacles[k]);
    for (const LinkCapsule& capsule : tip_body_) {
      const double d =
          capsule_shape_contact(R * capsule.a + p, R * capsule.b + p, capsule.radius, shape)
              .distance;
      if (d < nearest) {
        nearest = d;
        link = capsule.frame;
        obstacle = k;
      }
    }
  }
  if (!(nearest < margin)) return false;
  if (!describe) return true;
  std::snprintf(reason_, sizeof(reason_),
                "goal pose puts %s at %.3f m from obstacle %d (the arm keeps %.3f m)",
                chain_.frame_name(link).c_str(), nearest, gathered_id(obstacle),
                settings_.arm_avoidance.safety_distance);
  return true;
}

const DetourRequest* Planner::detour_request() const {
  return detour_pending_ ? &detour_request_ : nullptr;
}

void Planner::clear_detour() {
  detour_pending_ = false;
  detour_points_ = 0;
  detour_edge_ = 0;
  out_.detour = false;
}

void Planner::forget_detours() {
  clear_detour();
  detour_attempts_ = 0;
  detour_refused_ = false;
}

void Planner::request_detour(const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (!detour_planner_ || detour_refused_ || detour_attempts_ >= settings_.arm_detour.attempts) {
    return;
  }
  // Only once the DMP waits at its goal: a detour to the goal pose would leave a DMP still on its
  // way behind, and the task would pull the arm back to it afterwards.
  if ((out_.desired_position - task_->goal_position()).norm() > stall_goal_tolerance_) return;
  ++detour_attempts_;
  ++detour_request_.id;
  detour_request_.q = q;
  const Eigen::Matrix3d R = task_->goal_orientation().toRotationMatrix();
  detour_request_.goal.linear() = R;
  detour_request_.goal.translation() = task_->goal_position() - R * settings_.tool_offset;
  detour_request_.obstacles.clear();  // within the reserved capacity: no allocation
  for (int k = 0; k < obstacles_.gathered(); ++k) {
    detour_request_.obstacles.push_back(obstacles_.obstacles()[k]);
  }
  detour_pending_ = true;
  const std::size_t length = std::strlen(reason_);
  std::snprintf(reason_ + length, sizeof(reason_) - length, "; planning a detour");
}

Status Planner::deliver_detour(const DetourResult& result) {
  if (!detour_pending_ || result.id != detour_request_.id) return Status::kOk;  // a stale one
  if (result.found) {
    const int points = static_cast<int>(result.path.size());
    if (points < 2 || points > kMaxDetourPoints) return Status::kInvalidArgument;
    for (const Eigen::VectorXd& p : result.path) {
      if (p.size() != n_ || !p.allFinite()) return Status::kInvalidArgument;
    }
    if ((result.path.front() - detour_request_.q).cwiseAbs().maxCoeff() > 1e-9) {
      return Status::kInvalidArgument;
    }
  }
  detour_pending_ = false;
  if (out_.state != PlannerState::kStalled || !arm_stall_) return Status::kOk;
  if (!result.found) {
    detour_refused_ = true;
    const std::size_t length = std::strlen(reason_);
    std::snprintf(reason_ + length, sizeof(reason_) - length, ": none found, %s",
                  result.reason.c_str());
    return Status::kOk;
  }
  detour_points_ = static_cast<int>(result.path.size());
  for (int k = 0; k < detour_points_; ++k) detour_path_.col(k) = result.path[k];
  detour_edge_ = 0;
  detour_edge_profile_.plan(detour_path_.col(0), detour_path_.col(1), chain_.velocity_limits(),
                            settings_.arm_detour.speed_fraction);
  out_.state = PlannerState::kRunning;
  out_.fault = "";
  out_.detour = true;
  return Status::kOk;
}

void Planner::plan_detour_now() {
  if (detour_pending_ && detour_planner_) deliver_detour(detour_planner_->plan(detour_request_));
}

void Planner::follow_detour(const Eigen::Ref<const Eigen::VectorXd>& q) {
  const ApproachProfile::Progress progress = detour_edge_profile_.step(
      dt_, q, settings_.kp_joint, settings_.approach_tolerance, out_.joint_velocity);
  // The arm does not follow (a link held by an obstacle that moved or came since the plan): the
  // detour is given up, reported as the arm's stall, and another one asked for from here.
  const double lag = detour_edge_profile_.error().cwiseAbs().maxCoeff();
  if (progress == ApproachProfile::Progress::kTimedOut || lag > kDetourLag) {
    clear_detour();
    const double distance = (out_.measured_position - task_->goal_position()).norm();
    std::snprintf(reason_, sizeof(reason_),
                  "stalled %.2f m from the goal, the arm held on its detour: link %d at %.3f m "
                  "from an obstacle",
                  distance, out_.closest_link, out_.arm_clearance);
    out_.state = PlannerState::kStalled;
    out_.fault = reason_;
    stall_goal_distance_ = distance;
    restart_progress();  // (clears arm_stall_: the stall is the arm's, set after it)
    arm_stall_ = true;
    out_.joint_velocity.setZero();
    request_detour(q);
    return;
  }
  if (progress != ApproachProfile::Progress::kArrived) return;
  ++detour_edge_;
  if (detour_edge_ + 1 < detour_points_) {
    detour_edge_profile_.plan(q, detour_path_.col(detour_edge_ + 1), chain_.velocity_limits(),
                              settings_.arm_detour.speed_fraction);
    return;
  }
  // At the goal pose: the task tracks the DMP (at its goal) again, and the stall checks restart.
  clear_detour();
  restart_progress();
}

bool Planner::pushes_into_limit(const Eigen::Ref<const Eigen::VectorXd>& q, int joint,
                                double velocity) const {
  return dmpfield::pushes_into_limit(chain_, settings_.joint_limit_margin, q, joint, velocity);
}

void Planner::avoid(const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (arm_.num_constraints() == 0) return;
  // The metric weighs the change of the flange's twist (Cartesian modes while the DMP runs, also
  // while it is reported stalled or its goal blocked: the same task goes on); in the approach and
  // in joint mode, the change of the joint velocities.
  const bool dmp_task =
      detour_points_ == 0 &&
      (out_.state == PlannerState::kRunning || out_.state == PlannerState::kDone ||
       out_.state == PlannerState::kStalled || out_.state == PlannerState::kGoalBlocked);
  const Eigen::Matrix<double, 6, Eigen::Dynamic>* J = dmp_task ? task_->task_jacobian() : nullptr;
  const std::vector<bool>& blocked = task_->blocked();
  for (int i = 0; i < n_; ++i) frozen_[i] = J != nullptr && blocked[i];
  task_velocity_ = out_.joint_velocity;
  // A joint that the correction would push into its limit margin keeps its task velocity (or 0
  // when that pushes too): joint limits come before the links' distance.
  for (int pass = 0; pass <= n_; ++pass) {
    out_.joint_velocity = task_velocity_;
    out_.arm_constraints = arm_.enforce(J, frozen_, out_.joint_velocity);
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
