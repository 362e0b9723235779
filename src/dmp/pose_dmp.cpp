// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/dmp/pose_dmp.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "dmpfield/dmp/canonical_system.hpp"

namespace dmpfield {
namespace {

const Trajectory& checked(const Trajectory& position, const OrientationTrajectory& orientation) {
  if (position.dimensions() != 3) {
    std::ostringstream message;
    message << "6-DOF DMP: position demonstration has " << position.dimensions()
            << " dimensions, expected 3";
    throw std::invalid_argument(message.str());
  }
  if (position.size() >= 2 && orientation.size() >= 2 &&
      std::fabs(position.duration() - orientation.duration()) > 1e-9) {
    std::ostringstream message;
    message << "6-DOF DMP: position demonstration lasts " << position.duration()
            << " s, orientation demonstration " << orientation.duration()
            << " s, expected equal durations";
    throw std::invalid_argument(message.str());
  }
  return position;
}

}  // namespace

PoseDmp::PoseDmp(const DmpParameters& parameters, const Trajectory& position_demo,
                 const OrientationTrajectory& orientation_demo)
    : position_(parameters, checked(position_demo, orientation_demo)),
      orientation_(parameters, orientation_demo) {}

namespace {

DiscreteDmp checked_parts(DiscreteDmp position, const QuaternionDmp& orientation) {
  const DmpParameters& a = position.parameters();
  const DmpParameters& b = orientation.parameters();
  if (position.dimensions() != 3) {
    throw std::invalid_argument("6-DOF DMP: the position part has " +
                                std::to_string(position.dimensions()) + " dimensions, expected 3");
  }
  if (std::fabs(position.demo_duration() - orientation.demo_duration()) > 1e-9) {
    std::ostringstream message;
    message << "6-DOF DMP: the position part lasts " << position.demo_duration()
            << " s, the orientation part " << orientation.demo_duration()
            << " s, expected equal durations";
    throw std::invalid_argument(message.str());
  }
  if (a.alpha_z != b.alpha_z || a.beta() != b.beta() || a.alpha_x != b.alpha_x ||
      a.n_basis != b.n_basis || a.substeps != b.substeps || a.forcing_gate != b.forcing_gate ||
      a.gate_window != b.gate_window) {
    throw std::invalid_argument(
        "6-DOF DMP: the parts' parameters differ, expected the same alpha_z, beta_z, alpha_x, "
        "n_basis, substeps and gate");
  }
  return position;
}

}  // namespace

PoseDmp::PoseDmp(DiscreteDmp position, QuaternionDmp orientation)
    : position_(checked_parts(std::move(position), orientation)),
      orientation_(std::move(orientation)) {}

PoseDmpRollout::PoseDmpRollout(const PoseDmp& dmp, double time_scale)
    : dmp_(dmp),
      position_(dmp.position(), time_scale),
      orientation_(dmp.orientation(), time_scale) {}

Status PoseDmpRollout::reset(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                             const Eigen::Quaterniond& q0, const Eigen::Vector3d& omega0) {
  // Both parts are checked before either changes: on kInvalidArgument nothing was changed.
  if (!position_.valid_start(p0, v0) || !orientation_.valid_start(q0, omega0)) {
    return Status::kInvalidArgument;
  }
  position_.reset(p0, v0);
  orientation_.reset(q0, omega0);
  x_ = 1.0;
  t_ = 0.0;
  return Status::kOk;
}

Status PoseDmpRollout::resume(double t, const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                              const Eigen::Quaterniond& q0, const Eigen::Vector3d& omega0) {
  // Every check before any change: the position part must not move when the orientation fails.
  if (!(std::isfinite(t) && t >= 0.0) || !position_.valid_start(p0, v0) ||
      !orientation_.valid_start(q0, omega0)) {
    return Status::kInvalidArgument;
  }
  position_.resume(t, p0, v0);
  orientation_.resume(t, q0, omega0);
  x_ = position_.phase();
  t_ = t;
  return Status::kOk;
}

Status PoseDmpRollout::set_goal(const Eigen::Vector3d& position,
                                const Eigen::Quaterniond& orientation) {
  const Eigen::Vector3d old_position = position_.goal();
  if (position_.set_goal(position) != Status::kOk) return Status::kInvalidArgument;
  if (orientation_.set_goal(orientation) != Status::kOk) {
    position_.set_goal(old_position);
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

Status PoseDmpRollout::set_time_scale(double time_scale) {
  if (position_.set_time_scale(time_scale) != Status::kOk) return Status::kInvalidArgument;
  return orientation_.set_time_scale(time_scale);
}

Status PoseDmpRollout::step(double dt, const Eigen::Vector3d& coupling_position,
                            const Eigen::Vector3d& coupling_orientation, double slowdown) {
  if (!(std::isfinite(dt) && dt > 0.0) || !coupling_position.allFinite() ||
      !coupling_orientation.allFinite() || !valid_slowdown(slowdown)) {
    return Status::kInvalidArgument;
  }
  // Both parts share the phase and the basis (same parameters): one evaluation of the
  // activations and the gate per sub-step.
  const DmpParameters& parameters = dmp_.position().parameters();
  const ForcingTerm& forcing = dmp_.position().forcing();
  x_ = advance_phase(
      parameters, x_, dt, decay_(parameters, dt, position_.tau() * slowdown),
      [&](double x, double h) {
        const double g = forcing.gate(x);
        if (g == 0.0) {
          active_.count = 0;  // f = 0: no activation needed
        } else {
          forcing.basis().activations(x, active_);
        }
        position_.integrate(x, h, g, active_, coupling_position, slowdown);
        orientation_.integrate(x, h, g, active_, coupling_orientation, slowdown);
      },
      0);
  t_ += dt / slowdown;
  return Status::kOk;
}

}  // namespace dmpfield
