// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/dmp/quaternion_dmp.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "dmpfield/dmp/canonical_system.hpp"

#include "dmpfield/dmp/quaternion.hpp"

namespace dmpfield {

struct QuaternionDmp::Prepared {
  DmpParameters parameters;
  OrientationTrajectory demo;
  ForcingTerm forcing;
};

Eigen::MatrixXd QuaternionDmp::forcing_targets(const DmpParameters& parameters,
                                               const OrientationTrajectory& demo) {
  const int n = demo.size();
  const double T = demo.duration();
  const double alpha_z = parameters.alpha_z;
  const double beta_z = parameters.beta();
  const Eigen::Quaterniond goal = demo.q[n - 1];
  Eigen::MatrixXd F(n, 3);
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector3d error = rotation_error(goal, demo.q[j]);
    F.row(j) =
        T * T * demo.domega.row(j) - alpha_z * (beta_z * error.transpose() - T * demo.omega.row(j));
  }
  return F;
}

QuaternionDmp::Prepared QuaternionDmp::prepare(const DmpParameters& parameters,
                                               const OrientationTrajectory& raw) {
  parameters.validate();
  OrientationTrajectory demo = with_derivatives(raw);
  const Eigen::VectorXd x = demonstration_phases(demo.t, parameters.alpha_x);
  ForcingTerm forcing = learn_forcing_term(parameters, x, forcing_targets(parameters, demo));
  return Prepared{parameters, std::move(demo), std::move(forcing)};
}

QuaternionDmp::QuaternionDmp(const DmpParameters& parameters, const OrientationTrajectory& demo)
    : QuaternionDmp(prepare(parameters, demo)) {}

namespace {

const DmpParameters& validated(const DmpParameters& parameters) {
  parameters.validate();
  return parameters;
}

Eigen::Quaterniond unit(const Eigen::Quaterniond& q, const char* name) {
  if (!q.coeffs().allFinite() || std::fabs(q.norm() - 1.0) > 1e-5) {
    std::ostringstream message;
    message << "quaternion DMP " << name << ": |q| = " << q.norm()
            << ", expected a finite unit quaternion (to 1e-5)";
    throw std::invalid_argument(message.str());
  }
  return q.normalized();
}

}  // namespace

QuaternionDmp::QuaternionDmp(const DmpParameters& parameters, const Eigen::MatrixXd& weights,
                             const Eigen::Quaterniond& start, const Eigen::Quaterniond& goal,
                             const Eigen::Vector3d& start_velocity, double duration)
    : parameters_(validated(parameters)),
      demo_duration_(duration),
      demo_start_(unit(start, "start")),
      demo_goal_(unit(goal, "goal")),
      demo_start_velocity_(start_velocity),
      forcing_(BasisFunctions(parameters.n_basis, parameters.alpha_x), weights,
               parameters.forcing_gate, parameters.gate_window) {
  if (weights.cols() != 3 || !start_velocity.allFinite()) {
    std::ostringstream message;
    message << "quaternion DMP: " << weights.cols()
            << " weight columns, expected 3, and a finite start angular velocity";
    throw std::invalid_argument(message.str());
  }
  if (!(std::isfinite(duration) && duration > 0.0)) {
    std::ostringstream message;
    message << "quaternion DMP duration = " << duration << ": expected a finite value > 0 (s)";
    throw std::invalid_argument(message.str());
  }
}

QuaternionDmp::QuaternionDmp(Prepared prepared)
    : parameters_(prepared.parameters),
      demo_duration_(prepared.demo.duration()),
      demo_start_(prepared.demo.q.front()),
      demo_goal_(prepared.demo.q.back()),
      demo_start_velocity_(prepared.demo.omega.row(0).transpose()),
      forcing_(std::move(prepared.forcing)) {}

QuaternionDmpRollout::QuaternionDmpRollout(const QuaternionDmp& dmp, double time_scale)
    : dmp_(dmp),
      alpha_z_(dmp.parameters().alpha_z),
      beta_z_(dmp.parameters().beta()),
      tau_(time_scale * dmp.demo_duration()),
      q_(dmp.demo_start()),
      eta_(Eigen::Vector3d::Zero()),
      omega_(Eigen::Vector3d::Zero()),
      domega_(Eigen::Vector3d::Zero()),
      goal_(dmp.demo_goal()) {
  if (!(std::isfinite(time_scale) && time_scale > 0.0)) {
    std::ostringstream message;
    message << "time_scale = " << time_scale << ": expected a finite value > 0";
    throw std::invalid_argument(message.str());
  }
  reset(dmp.demo_start(), dmp.demo_start_velocity() / time_scale);
}

namespace {

bool is_unit(const Eigen::Quaterniond& q) {
  const double norm = q.coeffs().norm();
  return std::isfinite(norm) && std::fabs(norm - 1.0) <= 1e-5;
}

}  // namespace

Status QuaternionDmpRollout::reset(const Eigen::Quaterniond& q0, const Eigen::Vector3d& omega0) {
  if (!valid_start(q0, omega0)) return Status::kInvalidArgument;
  x_ = 1.0;
  t_ = 0.0;
  q_ = q0.normalized();
  omega_ = omega0;
  eta_ = tau_ * omega0;
  domega_.setZero();
  return Status::kOk;
}

Status QuaternionDmpRollout::resume(double t, const Eigen::Quaterniond& q0,
                                    const Eigen::Vector3d& omega0) {
  if (!(std::isfinite(t) && t >= 0.0) || !valid_start(q0, omega0)) return Status::kInvalidArgument;
  x_ = std::exp(-dmp_.parameters().alpha_x * t / tau_);
  t_ = t;
  q_ = q0.normalized();
  omega_ = omega0;
  eta_ = tau_ * omega0;
  domega_.setZero();
  return Status::kOk;
}

bool QuaternionDmpRollout::valid_start(const Eigen::Quaterniond& q0,
                                       const Eigen::Vector3d& omega0) const {
  return is_unit(q0) && omega0.allFinite();
}

Status QuaternionDmpRollout::set_goal(const Eigen::Quaterniond& goal) {
  if (!is_unit(goal)) return Status::kInvalidArgument;
  goal_ = goal.normalized();
  return Status::kOk;
}

Status QuaternionDmpRollout::set_time_scale(double time_scale) {
  if (!(std::isfinite(time_scale) && time_scale > 0.0)) return Status::kInvalidArgument;
  tau_ = time_scale * dmp_.demo_duration();
  eta_ = tau_ * omega_;
  return Status::kOk;
}

void QuaternionDmpRollout::integrate_state(double h, const Eigen::Vector3d& f,
                                           const Eigen::Vector3d& coupling, double tau) {
  const Eigen::Vector3d deta =
      (alpha_z_ * (beta_z_ * rotation_error(goal_, q_) - eta_) + f + coupling) / tau;
  eta_ += h * deta;
  q_ = quaternion_exp((0.5 * h / tau) * eta_) * q_;
  q_.normalize();
  omega_ = eta_ / tau;
  domega_ = deta / tau;
}

void QuaternionDmpRollout::integrate(double x, double h, const Eigen::Vector3d& coupling) {
  Eigen::Vector3d f;
  dmp_.forcing().evaluate(x, f);
  integrate_state(h, f, coupling, tau_);
}

void QuaternionDmpRollout::integrate(double x, double h, double g,
                                     const BasisFunctions::Active& active,
                                     const Eigen::Vector3d& coupling, double slowdown) {
  Eigen::Vector3d f;
  dmp_.forcing().evaluate(x, g, active, f);
  integrate_state(h, f, coupling, tau_ * slowdown);
}

Status QuaternionDmpRollout::step(double dt, const Eigen::Vector3d& coupling, double slowdown) {
  if (!(std::isfinite(dt) && dt > 0.0) || !coupling.allFinite() || !valid_slowdown(slowdown)) {
    return Status::kInvalidArgument;
  }
  const DmpParameters& parameters = dmp_.parameters();
  const double tau = tau_ * slowdown;  // phase stopping: tau_ itself when slowdown is 1
  x_ = advance_phase(
      parameters, x_, dt, decay_(parameters, dt, tau),
      [&](double x, double h) {
        Eigen::Vector3d f;
        dmp_.forcing().evaluate(x, f);
        integrate_state(h, f, coupling, tau);
      },
      0);
  t_ += dt / slowdown;
  return Status::kOk;
}

}  // namespace dmpfield
