// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// What an obstacle the nodes hold (dmp-planner, iiwa-sim) must lie within: a largest radius, a
/// workspace box its centre must lie in and a largest speed, in the world frame (the robot's
/// base), m and m/s. Live obstacles outside them are refused with the reason (OBSTACLES), and
/// configured ones are configuration errors, so that no input puts an absurd sphere (radius
/// 1e308, 100 m, 1 km away, at 1 km/s) into the planner's field or the simulator's physics.
/// The defaults are documented in config/README.md (`planner.obstacle_bounds`) and config/sim.yaml
/// (`obstacle_bounds`); both processes should use the same.
#pragma once

#include <Eigen/Core>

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
  double max_radius = 1.0;  ///< m
  WorkspaceBox workspace;   ///< the centre's box, m, world frame
  double max_speed = 5.0;   ///< m/s, |velocity|
};

}  // namespace dmpfield
