// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Unit-quaternion maps for orientation DMPs (report eq. 2.5, 2.6, 2.8; Ude et al. 2014).
/// Quaternions are Eigen::Quaterniond, written scalar first [w, x, y, z] in all I/O.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dmpfield {

/// log(q) = atan2(|u|, w) u / |u| for q = w + u, u != 0; else 0 (eq. 2.6, computed with atan2
/// so that it stays exact near the identity). For a unit q, 2 log(q) is its rotation vector on the
/// branch |2 log q| <= 2 pi (no shortest-rotation flip). Returns rad/2.
Eigen::Vector3d quaternion_log(const Eigen::Quaterniond& q);

/// exp(r) = cos|r| + sin|r| r/|r| (the identity for r = 0); the inverse of quaternion_log.
Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& r);

/// The rotation vector (rad) from `from` to `to`, in the world frame: 2 log(to * conj(from)) on the
/// shortest rotation, i.e. with the product's sign flipped when its scalar part is below -1e-9.
/// A rotation of exactly 180 degrees (scalar part within 1e-9 of 0) keeps the unflipped branch, so
/// the error stays continuous along a motion that starts there (the report's example, 2.2.1).
Eigen::Vector3d rotation_error(const Eigen::Quaterniond& to, const Eigen::Quaterniond& from);

/// The angle (rad, in [0, pi]) of the shortest rotation between two orientations.
double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

/// q0 (q0^-1 q1)^s (eq. 2.8) on the shortest rotation, s in [0, 1]; written in the world frame as
/// exp(s/2 rho) q0 with rho = rotation_error(q1, q0).
Eigen::Quaterniond slerp(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q1, double s);

}  // namespace dmpfield
