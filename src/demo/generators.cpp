// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/demo/generators.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "dmpfield/dmp/quaternion.hpp"

namespace dmpfield {
namespace {

void require_size(const Eigen::VectorXd& v, Eigen::Index size, const char* what) {
  if (v.size() != size) {
    std::ostringstream message;
    message << "demonstration " << what << " has " << v.size() << " values, expected " << size;
    throw std::invalid_argument(message.str());
  }
  if (!v.allFinite()) {
    std::ostringstream message;
    message << "demonstration " << what << " has a non-finite value";
    throw std::invalid_argument(message.str());
  }
}

// Samples a closed-form trajectory: value(d, t, y, dy, ddy) sets dimension d at time t.
template <class Value>
Trajectory sampled(double duration, double dt, Eigen::Index dims, Value value) {
  Trajectory demo;
  demo.t = sample_times(duration, dt);
  const Eigen::Index n = demo.t.size();
  demo.y.resize(n, dims);
  demo.dy.resize(n, dims);
  demo.ddy.resize(n, dims);
  for (Eigen::Index d = 0; d < dims; ++d) {
    for (Eigen::Index j = 0; j < n; ++j) {
      value(d, demo.t[j], demo.y(j, d), demo.dy(j, d), demo.ddy(j, d));
    }
  }
  return demo;
}

}  // namespace

Eigen::VectorXd sample_times(double duration, double dt) {
  if (!(std::isfinite(dt) && dt > 0.0)) {
    std::ostringstream message;
    message << "demonstration dt = " << dt << ": expected a finite value > 0";
    throw std::invalid_argument(message.str());
  }
  if (!(std::isfinite(duration) && duration >= 2.0 * dt)) {
    std::ostringstream message;
    message << "demonstration duration = " << duration << ": expected a finite value >= 2 dt";
    throw std::invalid_argument(message.str());
  }
  const Eigen::Index n = static_cast<Eigen::Index>(std::llround(duration / dt)) + 1;
  return Eigen::VectorXd::LinSpaced(n, 0.0, duration);
}

Trajectory min_accel_trajectory(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                                const Eigen::VectorXd& start_velocity,
                                const Eigen::VectorXd& goal_velocity, double duration, double dt) {
  const Eigen::Index dims = start.size();
  if (dims < 1) throw std::invalid_argument("demonstration start has no values");
  require_size(start, dims, "start");
  require_size(goal, dims, "goal");
  require_size(start_velocity, dims, "start_velocity");
  require_size(goal_velocity, dims, "goal_velocity");
  const double T = duration;
  // y = a0 + a1 t + a2 t^2 + a3 t^3 with y(0), y'(0), y(T), y'(T) given.
  return sampled(
      duration, dt, dims, [&](Eigen::Index d, double t, double& y, double& dy, double& ddy) {
        const double a0 = start[d];
        const double a1 = start_velocity[d];
        const double a2 =
            (3.0 * (goal[d] - start[d]) - (2.0 * start_velocity[d] + goal_velocity[d]) * T) /
            (T * T);
        const double a3 =
            (2.0 * (start[d] - goal[d]) + (start_velocity[d] + goal_velocity[d]) * T) / (T * T * T);
        y = a0 + t * (a1 + t * (a2 + t * a3));
        dy = a1 + t * (2.0 * a2 + 3.0 * a3 * t);
        ddy = 2.0 * a2 + 6.0 * a3 * t;
      });
}

Trajectory sine_trajectory(const Eigen::VectorXd& amplitude, const Eigen::VectorXd& frequency,
                           const Eigen::VectorXd& phase, const Eigen::VectorXd& offset,
                           double duration, double dt) {
  const Eigen::Index dims = amplitude.size();
  if (dims < 1) throw std::invalid_argument("demonstration amplitude has no values");
  require_size(amplitude, dims, "amplitude");
  require_size(frequency, dims, "frequency");
  require_size(phase, dims, "phase");
  require_size(offset, dims, "offset");
  return sampled(duration, dt, dims,
                 [&](Eigen::Index d, double t, double& y, double& dy, double& ddy) {
                   const double w = 2.0 * M_PI * frequency[d];
                   const double angle = w * t + phase[d];
                   y = offset[d] + amplitude[d] * std::sin(angle);
                   dy = amplitude[d] * w * std::cos(angle);
                   ddy = -amplitude[d] * w * w * std::sin(angle);
                 });
}

OrientationTrajectory slerp_trajectory(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q1,
                                       double duration, double dt, SlerpTimeLaw law) {
  for (const Eigen::Quaterniond* q : {&q0, &q1}) {
    const double norm = q->coeffs().norm();
    if (!std::isfinite(norm) || std::fabs(norm - 1.0) > 1e-5) {
      std::ostringstream message;
      message << "SLERP end quaternion has norm " << norm << ", expected 1 (within 1e-5)";
      throw std::invalid_argument(message.str());
    }
  }
  const Eigen::Quaterniond start = q0.normalized();
  const Eigen::Vector3d rho = rotation_error(q1.normalized(), start);
  OrientationTrajectory demo;
  demo.t = sample_times(duration, dt);
  const Eigen::Index n = demo.t.size();
  demo.q.resize(n);
  demo.omega.resize(n, 3);
  demo.domega.resize(n, 3);
  const double T = duration;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double u = demo.t[j] / T;
    double s = u, ds = 1.0 / T, dds = 0.0;
    if (law == SlerpTimeLaw::kCubic) {
      s = u * u * (3.0 - 2.0 * u);
      ds = 6.0 * u * (1.0 - u) / T;
      dds = (6.0 - 12.0 * u) / (T * T);
    }
    demo.q[j] = quaternion_exp(0.5 * s * rho) * start;
    demo.omega.row(j) = ds * rho.transpose();
    demo.domega.row(j) = dds * rho.transpose();
  }
  return demo;
}

}  // namespace dmpfield
