// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// What an obstacle the nodes hold (dmp-planner, iiwa-sim) must lie within: a largest extent, a
/// workspace box its centre must lie in and a largest speed, in the world frame (the robot's
/// base), m and m/s. Live obstacles outside them are refused with the reason (OBSTACLES), and
/// configured ones are configuration errors, so that no input puts an absurd solid (radius
/// 1e308, 100 m, 1 km away, at 1 km/s) into the planner's field or the simulator's physics.
/// Per shape (coupling/shapes.hpp; every shape a core dilated by radius):
/// - sphere: radius (an ellipsoid's largest semi-axis) <= max_radius, its centre in the box;
/// - box: radius <= max_radius and its corner's distance from the centre, |half_extents| +
///   radius, <= max_radius; the centre in the box;
/// - capsule: radius <= max_radius and half_length + radius <= max_radius; the centre (the
///   segment's midpoint) in the box;
/// - plane: a half-space, unbounded by nature: no extent bounds it. Its point (position) must lie
///   in the box, its normal be unit (message_checks.hpp), its offset radius <= max_radius.
/// The speed |velocity| <= max_speed for every shape.
/// The defaults are documented in config/README.md (`planner.obstacle_bounds`) and config/sim.yaml
/// (`obstacle_bounds`); both processes should use the same.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "dmpfield/coupling/shapes.hpp"

namespace dmpfield {

/// An axis-aligned box in the world frame (m): min <= max on each axis.
struct WorkspaceBox {
  Eigen::Vector3d min = Eigen::Vector3d(-3, -3, -1);  ///< m, the lower corner (x, y, z)
  Eigen::Vector3d max = Eigen::Vector3d(3, 3, 3);     ///< m, the upper corner (x, y, z)
  /// True when p (m, world) lies in the box, bounds included; false for a NaN coordinate.
  /// Allocates nothing.
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

/// The bounds of an obstacle (see the file's summary).
struct ObstacleBounds {
  double max_radius = 1.0;  ///< m, the largest radius and extent (largest_extent)
  WorkspaceBox workspace;   ///< the centre's (a plane's point's) box, m, world frame
  double max_speed = 5.0;   ///< m/s, |velocity|
};

/// The extent of a solid that ObstacleBounds::max_radius bounds, m: a sphere's radius, a box's
/// |half_extents| + radius (the distance of its farthest point from the centre), a capsule's
/// half_length + radius; a plane's offset radius (the half-space itself is unbounded). NaN in,
/// NaN out. Allocates nothing.
inline double largest_extent(ShapeKind kind, const Eigen::Vector3d& half_extents,
                             double half_length, double radius) {
  switch (kind) {
    case ShapeKind::kBox:
      return half_extents.norm() + radius;
    case ShapeKind::kCapsule:
      return std::fabs(half_length) + radius;
    case ShapeKind::kSphere:
    case ShapeKind::kPlane:
      break;
  }
  return radius;
}

}  // namespace dmpfield
