// SPDX-License-Identifier: BSD-3-Clause
// ArmSimulator (arm_simulator.hpp): construction, commands, the step under ODE's error trap,
// the projection onto the joint limits and the measured state. The ODE world is built in
// arm_world.cpp, obstacles and contacts are handled in arm_contacts.cpp.
#include "sim/arm_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "sim/ode_support.hpp"

namespace dmpfield::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

void validate(const ArmModel& model, const SimParameters& p) {
  const SerialChain& chain = model.chain;
  if (!(p.dt > 0.0)) throw std::invalid_argument("dt = " + number(p.dt) + ", expected > 0");
  if (!(p.watchdog_timeout > 0.0)) {
    throw std::invalid_argument("watchdog_timeout = " + number(p.watchdog_timeout) +
                                ", expected > 0");
  }
  if (!(p.contact_stiffness > 0.0)) {
    throw std::invalid_argument("contact_stiffness = " + number(p.contact_stiffness) +
                                ", expected > 0");
  }
  if (!(p.contact_damping >= 0.0)) {
    throw std::invalid_argument("contact_damping = " + number(p.contact_damping) +
                                ", expected >= 0");
  }
  if (!(p.contact_friction >= 0.0)) {
    throw std::invalid_argument("contact_friction = " + number(p.contact_friction) +
                                ", expected >= 0");
  }
  if (p.initial_q.size() != chain.num_joints()) {
    throw std::invalid_argument("initial_q has " + std::to_string(p.initial_q.size()) +
                                " entries, expected " + std::to_string(chain.num_joints()) +
                                " (the joints of " + model.source + ")");
  }
  for (int j = 0; j < chain.num_joints(); ++j) {
    const JointLimits& limits = chain.limits(j);
    if (!(limits.lower > -kPi && limits.upper < kPi)) {
      throw std::invalid_argument(model.source + ": joint " + chain.joint_names()[j] + " limits [" +
                                  number(limits.lower) + ", " + number(limits.upper) +
                                  "], expected inside (-pi, pi) for the ODE hinge stops");
    }
    const double q = p.initial_q(j);
    if (!(q >= limits.lower && q <= limits.upper)) {
      throw std::invalid_argument("initial_q[" + std::to_string(j) + "] = " + number(q) +
                                  ", expected within the limits [" + number(limits.lower) + ", " +
                                  number(limits.upper) + "] of " + chain.joint_names()[j]);
    }
  }
  if (p.fixtures.size() > static_cast<std::size_t>(ArmSimulator::kMaxFixtures)) {
    throw std::invalid_argument("fixtures: " + std::to_string(p.fixtures.size()) +
                                " entries, expected at most " +
                                std::to_string(ArmSimulator::kMaxFixtures));
  }
  for (std::size_t i = 0; i < p.fixtures.size(); ++i) {
    const Shape& fixture = p.fixtures[i];
    const std::string name =
        "fixtures[" + std::to_string(i) + "] (" + to_string(fixture.kind) + "): ";
    if (!fixture.is_valid()) {
      throw std::invalid_argument(name +
                                  "invalid parameters, expected finite values, a rotation "
                                  "orthonormal with det 1, half_extents > 0 (box), radius > 0 "
                                  "(capsule), radius >= 0, half_length >= 0 and a unit normal");
    }
    const std::string outside = ArmSimulator::outside_bounds(fixture);
    if (!outside.empty()) throw std::invalid_argument(name + outside);
  }
}

// ODE's error reporting. Its error and debug handlers must not return (ODE aborts after them).
// Every input to ODE is validated and bounded (validate, check_obstacle_input), so they are not
// expected to run; if they do, the process ends at once with the fault line and
// ArmSimulator::kOdeFailureExitCode, without unwinding through ODE's frames (arm_simulator.hpp).
[[noreturn]] void on_ode_failure(const char* kind, int errnum, const char* format, va_list ap) {
  char text[320];
  const int n = std::snprintf(text, sizeof(text), "iiwa-sim: fatal: ODE %s %d: ", kind, errnum);
  std::vsnprintf(text + n, sizeof(text) - static_cast<std::size_t>(n), format, ap);
  std::fprintf(stderr, "%s; the simulator exits (code %d)\n", text,
               ArmSimulator::kOdeFailureExitCode);
  std::fflush(stderr);
  std::_Exit(ArmSimulator::kOdeFailureExitCode);
}

void on_ode_error(int errnum, const char* format, va_list ap) {
  on_ode_failure("error", errnum, format, ap);
}

void on_ode_debug(int errnum, const char* format, va_list ap) {
  on_ode_failure("internal error", errnum, format, ap);
}

std::int64_t& ode_messages() {
  static std::int64_t messages = 0;
  return messages;
}

void on_ode_message(int, const char*, va_list) { ++ode_messages(); }

}  // namespace

double guard_velocity(double v, double q, double lower, double upper, double dt, double a) {
  const auto allowed = [dt, a](double distance) {
    return distance > 0.0 ? std::min(distance / dt, std::sqrt(2.0 * a * distance)) : 0.0;
  };
  if (v > 0.0) return std::min(v, allowed(upper - q));
  if (v < 0.0) return std::max(v, -allowed(q - lower));
  return v;
}

ArmSimulator::ArmSimulator(const ArmModel& model, const SimParameters& parameters)
    : model_(model),
      parameters_(parameters),
      num_joints_(model.chain.num_joints()),
      chain_data_(model.chain),
      qd_command_(Eigen::VectorXd::Zero(model.chain.num_joints())) {
  validate(model, parameters);
  const double h = parameters.dt;
  const double kp = parameters.contact_stiffness;
  const double kd = parameters.contact_damping;
  contact_erp_ = h * kp / (h * kp + kd);
  contact_cfm_ = 1.0 / (h * kp + kd);
  const int n = num_joints_;
  state_.q = parameters.initial_q;
  state_.qd = Eigen::VectorXd::Zero(n);
  state_.qd_target = Eigen::VectorXd::Zero(n);
  state_.tau = Eigen::VectorXd::Zero(n);
  bodies_.resize(n);
  joints_.resize(n);
  feedback_.resize(n);
  q_bounded_ = Eigen::VectorXd::Zero(n);
  qd_bounded_ = Eigen::VectorXd::Zero(n);
  fixture_geoms_.resize(parameters.fixtures.size());
  fixture_boxes_.resize(parameters.fixtures.size());

  dInitODE2(0);
  dAllocateODEDataForThread(dAllocateMaskAll);
  dSetErrorHandler(&on_ode_error);
  dSetDebugHandler(&on_ode_debug);
  dSetMessageHandler(&on_ode_message);
  build_world(parameters.initial_q);
  update_state(0.0);
}

ArmSimulator::~ArmSimulator() {
  destroy_world();
  // After a fault ODE's process-wide default threading still lists the interrupted step's job
  // (its code is not exception-safe), and closing it would assert: ODE stays initialised then.
  // The threading object stays reachable from ODE's globals, so nothing leaks.
  if (!faulted_) dCloseODE();
}

CommandOutcome ArmSimulator::command_velocities(const double* v, std::int64_t status_utime,
                                                double now) {
  CommandOutcome outcome;
  for (int j = 0; j < num_joints_; ++j) {
    const double limit = model_.chain.limits(j).velocity;
    qd_command_(j) = std::clamp(v[j], -limit, limit);
    if (qd_command_(j) != v[j]) ++outcome.clamped_joints;
  }
  last_command_time_ = now;
  state_.command_utime = status_utime;
  outcome.resumed = state_.watchdog_engaged;
  state_.watchdog_engaged = false;
  return outcome;
}

StepEvents ArmSimulator::step(double now) {
  StepEvents events;
  const double dt = parameters_.dt;
  if (!state_.watchdog_engaged && now - last_command_time_ > parameters_.watchdog_timeout) {
    state_.watchdog_engaged = true;
    events.watchdog_engaged = true;
  }
  for (int j = 0; j < num_joints_; ++j) {
    const JointLimits& limits = model_.chain.limits(j);
    const double v = state_.watchdog_engaged || faulted_ ? 0.0 : qd_command_(j);
    state_.qd_target(j) =
        guard_velocity(v, state_.q(j), limits.lower, limits.upper, dt, kLimitDeceleration);
    dJointSetHingeParam(joints_[j], dParamVel, state_.qd_target(j));
  }

  events.obstacles_expired = obstacles_.expire(now);
  state_.num_obstacles = obstacles_.size();
  place_obstacles(now);

  state_.num_contacts = 0;
  state_.contact_links = 0;
  if (!faulted_) {
    advance();
    if (!project_onto_limits()) {
      hold_after_fault("ODE produced a non-finite joint state");
      events.fault = true;
    }
  }
  state_.contacts_total += state_.num_contacts;
  state_.ode_warnings = ode_messages();

  ++state_.steps;
  state_.sim_time = static_cast<double>(state_.steps) * dt;
  update_state(now + dt);
  return events;
}

void ArmSimulator::advance() {
  dSpaceCollide2(reinterpret_cast<dGeomID>(arm_space_), reinterpret_cast<dGeomID>(obstacle_space_),
                 this, &ArmSimulator::near_callback);
  if (parameters_.stepper == Stepper::kQuickStep) {
    dWorldQuickStep(world_, parameters_.dt);
  } else {
    dWorldStep(world_, parameters_.dt);
  }
  dJointGroupEmpty(contact_group_);
}

void ArmSimulator::hold_after_fault(const char* reason) {
  std::snprintf(fault_text_.data(), fault_text_.size(), "%.200s; arm held at t = %.3f s", reason,
                state_.sim_time);
  faulted_ = true;
  state_.fault = fault_text_.data();
  // The world is destroyed and a new one built at the last good pose (the state before the
  // failed step), at rest.
  destroy_world();
  build_world(state_.q);
}

bool ArmSimulator::project_onto_limits() {
  bool outside = false;
  for (int j = 0; j < num_joints_; ++j) {
    const JointLimits& limits = model_.chain.limits(j);
    const double q = dJointGetHingeAngle(joints_[j]);
    const double qd = dJointGetHingeAngleRate(joints_[j]);
    if (!std::isfinite(q) || !std::isfinite(qd)) return false;
    double& qb = q_bounded_(j);
    double& qdb = qd_bounded_(j);
    qb = std::clamp(q, limits.lower, limits.upper);
    qdb = std::clamp(qd, -limits.velocity, limits.velocity);
    if ((qb >= limits.upper && qdb > 0.0) || (qb <= limits.lower && qdb < 0.0)) qdb = 0.0;
    outside = outside || qb != q || qdb != qd;
  }
  if (outside) place_bodies(q_bounded_, &qd_bounded_);
  return true;
}

void ArmSimulator::update_state(double t) {
  state_.joints_at_limit = 0;
  for (int j = 0; j < num_joints_; ++j) {
    const JointLimits& limits = model_.chain.limits(j);
    state_.q(j) = dJointGetHingeAngle(joints_[j]);
    state_.qd(j) = dJointGetHingeAngleRate(joints_[j]);
    if (state_.q(j) >= limits.upper - kLimitTolerance ||
        state_.q(j) <= limits.lower + kLimitTolerance) {
      state_.joints_at_limit |= std::int32_t{1} << j;
    }
    dVector3 anchor;
    dVector3 axis;
    dJointGetHingeAnchor(joints_[j], anchor);
    dJointGetHingeAxis(joints_[j], axis);
    const Eigen::Vector3d r = to_eigen(anchor) - to_eigen(dBodyGetPosition(bodies_[j]));
    const dJointFeedback& feedback = feedback_[j];
    state_.tau(j) = (to_eigen(feedback.t1) - r.cross(to_eigen(feedback.f1))).dot(to_eigen(axis));
  }
  update_clearances(t);
}

}  // namespace dmpfield::sim
