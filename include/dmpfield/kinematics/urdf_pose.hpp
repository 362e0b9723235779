/// @file
/// Conversion of urdfdom poses, for code that reads URDF models with urdfdom (the kinematics and
/// the simulator); needs urdfdom's headers.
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
