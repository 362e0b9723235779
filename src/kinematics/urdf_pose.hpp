// SPDX-License-Identifier: BSD-3-Clause
// Conversion of urdfdom poses for the URDF reader (serial_chain.cpp). Private to src/kinematics/:
// urdfdom is a private dependency of dmpfield_kinematics and no public header includes it.
#pragma once

#include <urdf_model/pose.h>

#include <Eigen/Geometry>

namespace dmpfield {

// The rigid transform of a URDF <origin> (translation, then rotation; quaternion normalised).
inline Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  return X;
}

}  // namespace dmpfield
