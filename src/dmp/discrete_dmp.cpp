// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/dmp/discrete_dmp.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "dmpfield/dmp/canonical_system.hpp"

namespace dmpfield {

namespace {

// Per-dimension amplitude factor of ForcingScaling::kGoalMinusStart: (g - y0) of the rollout over
// (g - y0) of the demonstration; 1 where the demonstration does not move.
constexpr double kMinAmplitude = 1e-10;

}  // namespace

struct DiscreteDmp::Prepared {
  DmpParameters parameters;
  double duration;
  Eigen::VectorXd start, goal, start_velocity;
  ForcingTerm forcing;
};

Eigen::MatrixXd DiscreteDmp::forcing_targets(const DmpParameters& parameters,
                                             const Trajectory& demo) {
  const int n = demo.size();
  const double T = demo.duration();
  const double alpha_z = parameters.alpha_z;
  const double beta_z = parameters.beta();
  const Eigen::RowVectorXd goal = demo.y.row(n - 1);
  const Eigen::RowVectorXd amplitude = goal - demo.y.row(0);
  Eigen::MatrixXd F(n, demo.dimensions());
  // Column by column (contiguous in the column-major trajectory), the same operations per entry.
  for (int d = 0; d < demo.dimensions(); ++d) {
    F.col(d) = T * T * demo.ddy.col(d).array() -
               alpha_z * (beta_z * (goal[d] - demo.y.col(d).array()) - T * demo.dy.col(d).array());
  }
  if (parameters.forcing_scaling == ForcingScaling::kGoalMinusStart) {
    for (int d = 0; d < demo.dimensions(); ++d) {
      if (std::fabs(amplitude[d]) > kMinAmplitude) F.col(d) /= amplitude[d];
    }
  }
  return F;
}

DiscreteDmp::Prepared DiscreteDmp::prepare(const DmpParameters& parameters, const Trajectory& raw) {
  parameters.validate();
  const auto learn = [&](const Trajectory& demo, const Eigen::MatrixXd& F) {
    const Eigen::VectorXd x = demonstration_phases(demo.t, parameters.alpha_x);
    ForcingTerm forcing = learn_forcing_term(parameters, x, F);
    return Prepared{parameters,
                    demo.duration(),
                    demo.y.row(0).transpose(),
                    demo.y.row(demo.size() - 1).transpose(),
                    demo.dy.row(0).transpose(),
                    std::move(forcing)};
  };
  // A demonstration with both derivatives is used in place: with_derivatives would validate it
  // and copy it unchanged (four T x D matrices, their pages faulted in and freed each fit). Its
  // values are checked through the targets, which read each of them: a non-finite value makes a
  // target non-finite, and only then validate() runs, to name it.
  if (raw.dy.size() != 0 && raw.ddy.size() != 0) {
    raw.validate_shape();
    const Eigen::MatrixXd F = forcing_targets(parameters, raw);
    if (!all_finite(F)) raw.validate();
    return learn(raw, F);
  }
  const Trajectory demo = with_derivatives(raw);
  return learn(demo, forcing_targets(parameters, demo));
}

DiscreteDmp::DiscreteDmp(const DmpParameters& parameters, const Trajectory& demo)
    : DiscreteDmp(prepare(parameters, demo)) {}

namespace {

const DmpParameters& validated(const DmpParameters& parameters) {
  parameters.validate();
  return parameters;
}

void require_dimensions(const Eigen::VectorXd& v, Eigen::Index dims, const char* name) {
  if (v.size() != dims || !v.allFinite()) {
    std::ostringstream message;
    message << "DMP " << name << ": " << v.size() << " values, expected " << dims
            << " finite values (one per weight column)";
    throw std::invalid_argument(message.str());
  }
}

}  // namespace

DiscreteDmp::DiscreteDmp(const DmpParameters& parameters, const Eigen::MatrixXd& weights,
                         const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                         const Eigen::VectorXd& start_velocity, double duration)
    : parameters_(validated(parameters)),
      demo_duration_(duration),
      demo_start_(start),
      demo_goal_(goal),
      demo_start_velocity_(start_velocity),
      forcing_(BasisFunctions(parameters.n_basis, parameters.alpha_x), weights,
               parameters.forcing_gate, parameters.gate_window) {
  require_dimensions(start, weights.cols(), "start");
  require_dimensions(goal, weights.cols(), "goal");
  require_dimensions(start_velocity, weights.cols(), "start velocity");
  if (!(std::isfinite(duration) && duration > 0.0)) {
    std::ostringstream message;
    message << "DMP duration = " << duration << ": expected a finite value > 0 (s)";
    throw std::invalid_argument(message.str());
  }
}

DiscreteDmp::DiscreteDmp(Prepared prepared)
    : parameters_(prepared.parameters),
      demo_duration_(prepared.duration),
      demo_start_(std::move(prepared.start)),
      demo_goal_(std::move(prepared.goal)),
      demo_start_velocity_(std::move(prepared.start_velocity)),
      forcing_(std::move(prepared.forcing)) {}

DiscreteDmpRollout::DiscreteDmpRollout(const DiscreteDmp& dmp, double time_scale)
    : dmp_(dmp),
      alpha_z_(dmp.parameters().alpha_z),
      beta_z_(dmp.parameters().beta()),
      tau_(time_scale * dmp.demo_duration()),
      y_(dmp.demo_start()),
      z_(dmp.dimensions()),
      dy_(dmp.demo_start_velocity()),
      ddy_(Eigen::VectorXd::Zero(dmp.dimensions())),
      goal_(dmp.demo_goal()),
      start_(dmp.demo_start()),
      amplitude_(Eigen::VectorXd::Ones(dmp.dimensions())),
      f_(dmp.dimensions()) {
  if (!(std::isfinite(time_scale) && time_scale > 0.0)) {
    std::ostringstream message;
    message << "time_scale = " << time_scale << ": expected a finite value > 0";
    throw std::invalid_argument(message.str());
  }
  reset(dmp.demo_start(), dmp.demo_start_velocity() / time_scale);
}

Status DiscreteDmpRollout::reset(const Eigen::Ref<const Eigen::VectorXd>& y0,
                                 const Eigen::Ref<const Eigen::VectorXd>& dy0) {
  if (!valid_start(y0, dy0)) return Status::kInvalidArgument;
  x_ = 1.0;
  t_ = 0.0;
  y_ = y0;
  start_ = y0;
  dy_ = dy0;
  z_ = tau_ * dy0;
  ddy_.setZero();
  update_amplitude();
  return Status::kOk;
}

Status DiscreteDmpRollout::resume(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
                                  const Eigen::Ref<const Eigen::VectorXd>& dy) {
  if (!(std::isfinite(t) && t >= 0.0) || !valid_start(y, dy)) return Status::kInvalidArgument;
  x_ = std::exp(-dmp_.parameters().alpha_x * t / tau_);
  t_ = t;
  y_ = y;
  dy_ = dy;
  z_ = tau_ * dy;
  ddy_.setZero();
  return Status::kOk;
}

bool DiscreteDmpRollout::valid_start(const Eigen::Ref<const Eigen::VectorXd>& y0,
                                     const Eigen::Ref<const Eigen::VectorXd>& dy0) const {
  return y0.size() == dimensions() && dy0.size() == dimensions() && y0.allFinite() &&
         dy0.allFinite();
}

Status DiscreteDmpRollout::set_goal(const Eigen::Ref<const Eigen::VectorXd>& goal) {
  if (goal.size() != dimensions() || !goal.allFinite()) return Status::kInvalidArgument;
  goal_ = goal;
  update_amplitude();
  return Status::kOk;
}

Status DiscreteDmpRollout::set_time_scale(double time_scale) {
  if (!(std::isfinite(time_scale) && time_scale > 0.0)) return Status::kInvalidArgument;
  tau_ = time_scale * dmp_.demo_duration();
  z_ = tau_ * dy_;
  return Status::kOk;
}

void DiscreteDmpRollout::update_amplitude() {
  if (dmp_.parameters().forcing_scaling != ForcingScaling::kGoalMinusStart) return;
  for (int d = 0; d < dimensions(); ++d) {
    const double demo_amplitude = dmp_.demo_goal()[d] - dmp_.demo_start()[d];
    amplitude_[d] =
        std::fabs(demo_amplitude) > kMinAmplitude ? (goal_[d] - start_[d]) / demo_amplitude : 1.0;
  }
}

template <bool kCoupled>
void DiscreteDmpRollout::integrate_state(double h, const double* coupling, double tau) {
  const int dims = dimensions();
  double* y = y_.data();
  double* z = z_.data();
  double* dy = dy_.data();
  double* ddy = ddy_.data();
  const double* goal = goal_.data();
  const double* amplitude = amplitude_.data();
  const double* f = f_.data();
  // One division a step: the four of each dimension by tau are products with 1 / tau (within an
  // ulp of the quotients).
  const double inverse_tau = 1.0 / tau;
  const double h_over_tau = h * inverse_tau;
  for (int d = 0; d < dims; ++d) {
    double force = alpha_z_ * (beta_z_ * (goal[d] - y[d]) - z[d]) + amplitude[d] * f[d];
    if (kCoupled) force += coupling[d];
    const double dz = force * inverse_tau;
    z[d] += h * dz;
    y[d] += h_over_tau * z[d];
    dy[d] = z[d] * inverse_tau;
    ddy[d] = dz * inverse_tau;
  }
}

void DiscreteDmpRollout::integrate(double x, double h,
                                   const Eigen::Ref<const Eigen::VectorXd>& coupling) {
  dmp_.forcing().evaluate(x, f_);
  integrate_state<true>(h, coupling.data(), tau_);
}

void DiscreteDmpRollout::integrate(double x, double h, double g,
                                   const BasisFunctions::Active& active,
                                   const Eigen::Ref<const Eigen::VectorXd>& coupling,
                                   double slowdown) {
  dmp_.forcing().evaluate(x, g, active, f_);
  integrate_state<true>(h, coupling.data(), tau_ * slowdown);
}

Status DiscreteDmpRollout::step(double dt, const Eigen::Ref<const Eigen::VectorXd>& coupling,
                                double slowdown) {
  if (!(std::isfinite(dt) && dt > 0.0) || coupling.size() != dimensions() ||
      !coupling.allFinite() || !valid_slowdown(slowdown)) {
    return Status::kInvalidArgument;
  }
  const DmpParameters& parameters = dmp_.parameters();
  // Phase stopping scales tau of both systems (s = 1: tau_ * 1.0 == tau_ and dt / 1.0 == dt
  // exactly, the step of no phase stopping to the last bit).
  const double tau = tau_ * slowdown;
  x_ = advance_phase(
      parameters, x_, dt, decay_(parameters, dt, tau),
      [&](double x, double h) {
        dmp_.forcing().evaluate(x, f_, cell_);
        integrate_state<true>(h, coupling.data(), tau);
      },
      0);
  t_ += dt / slowdown;
  return Status::kOk;
}

Status DiscreteDmpRollout::step(double dt) {
  if (!(std::isfinite(dt) && dt > 0.0)) return Status::kInvalidArgument;
  const DmpParameters& parameters = dmp_.parameters();
  x_ = advance_phase(
      parameters, x_, dt, decay_(parameters, dt, tau_),
      [&](double x, double h) {
        dmp_.forcing().evaluate(x, f_, cell_);
        integrate_state<false>(h, nullptr, tau_);
      },
      0);
  t_ += dt;
  return Status::kOk;
}

}  // namespace dmpfield
