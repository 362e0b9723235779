// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// What a URDF says about the links of a serial chain besides their joints: each link's mass
/// properties (`<inertial>`) and collision shapes (`<collision>`), as SerialChain reads them, so
/// that a physics engine can build its rigid bodies from the same one parse. Units: m, kg, kg m^2.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dmpfield {

/// Kind of a URDF collision geometry.
enum class GeometryType { kSphere, kBox, kCylinder, kMesh };

/// One `<collision>` element of a link, posed in the link's frame F. Sizes are >= 0 (SerialChain
/// rejects negative ones); a mesh has no size here (its file is not read).
struct LinkCollision {
  int frame = 0;                              ///< SerialChain frame of the link
  GeometryType type = GeometryType::kSphere;  ///< which of the size members apply
  /// Pose of the shape S in F (the URDF `<origin>`); a cylinder lies along S's z axis.
  Eigen::Isometry3d X_FS = Eigen::Isometry3d::Identity();
  double radius = 0.0;                             ///< m, sphere and cylinder
  double length = 0.0;                             ///< m, cylinder
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< m, box edge lengths along S's x, y, z
};

/// The `<inertial>` element of a link, in the link's frame F.
struct LinkInertial {
  double mass = 0.0;  ///< kg
  /// Pose of the inertial frame I in F: I's origin is the centre of mass.
  Eigen::Isometry3d X_FI = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d I_I = Eigen::Matrix3d::Zero();  ///< kg m^2, about the centre of mass, axes of I
};

}  // namespace dmpfield
