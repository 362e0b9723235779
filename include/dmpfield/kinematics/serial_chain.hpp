// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Constant model of a serial chain of revolute and fixed joints, read from a URDF (Pinocchio's
/// Model; the per-call state lives in ChainData). Units: m, rad, rad/s, N m.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/kinematics/link_capsule.hpp"
#include "dmpfield/kinematics/link_model.hpp"

namespace dmpfield {

/// Limits of one revolute joint as given by the URDF `<limit>` element.
struct JointLimits {
  double lower;     ///< rad
  double upper;     ///< rad, > lower
  double velocity;  ///< rad/s, > 0
  double effort;    ///< N m, > 0
};

/// The frames of the chain are the links from base_link (frame 0) to tip_link (frame
/// num_frames() - 1), in order. W is the base link's frame: every pose is expressed in it.
/// Frame f > 0 sits at X_PF(f) * R(a_j, q_j) from its parent frame f - 1, where X_PF(f) is the
/// URDF joint origin and R(a_j, q_j) the rotation by q_j about the unit axis a_j (in frame f)
/// when the joint j = frame_joint(f) is revolute; fixed joints have no rotation. Constant after
/// construction; the accessors allocate nothing.
class SerialChain {
 public:
  /// Parses the URDF file with urdfdom and walks base_link -> tip_link. Throws std::runtime_error
  /// naming the file and what is wrong: unreadable or malformed file, missing link, tip_link not a
  /// descendant of base_link, a moving joint that is not revolute, bad limits, no revolute joint
  /// on the chain, or a collision geometry of negative size. Allocates.
  static SerialChain from_urdf_file(const std::string& path,
                                    const std::string& base_link = "iiwa_link_0",
                                    const std::string& tip_link = "iiwa_link_ee");
  /// As from_urdf_file for URDF text; messages name the source `<urdf string>`.
  static SerialChain from_urdf_string(const std::string& xml, const std::string& base_link,
                                      const std::string& tip_link);

  /// N, the number of moving (revolute) joints, >= 1.
  int num_joints() const { return static_cast<int>(joint_names_.size()); }
  /// Number of frames (links) from base to tip, both included.
  int num_frames() const { return static_cast<int>(frame_names_.size()); }
  int tip_frame() const { return num_frames() - 1; }  ///< frame of tip_link, num_frames() - 1

  /// Frame of the link named link_name, -1 when it is not on the chain.
  int frame_index(const std::string& link_name) const;
  /// Link name of a frame. Preconditions for the accessors below (not checked):
  /// 0 <= frame < num_frames(), 0 <= joint < num_joints().
  const std::string& frame_name(int frame) const { return frame_names_[frame]; }
  /// Link names, indexed by frame (base first).
  const std::vector<std::string>& frame_names() const { return frame_names_; }
  /// URDF names of the revolute joints, indexed by joint (base to tip).
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  const JointLimits& limits(int joint) const { return limits_[joint]; }  ///< URDF limits of joint
  /// Lower joint limits (rad, size N). The three limit vectors are there for clamping without a
  /// loop over limits().
  const Eigen::VectorXd& lower_limits() const { return lower_; }
  const Eigen::VectorXd& upper_limits() const { return upper_; }  ///< upper joint limits (rad, N)
  /// Joint velocity limits (rad/s, size N).
  const Eigen::VectorXd& velocity_limits() const { return velocity_; }

  /// X_PF(f): pose of frame f's joint origin in its parent frame f - 1; identity for frame 0.
  const Eigen::Isometry3d& parent_transform(int frame) const { return X_PF_[frame]; }
  /// Index of the revolute joint between frame f - 1 and f, -1 for a fixed joint and for frame 0.
  int frame_joint(int frame) const { return frame_joint_[frame]; }
  /// Frame moved by joint j (the joint's child link); increasing in j.
  int joint_frame(int joint) const { return joint_frame_[joint]; }
  /// Unit rotation axis a_j of joint j, in the frame joint_frame(j).
  const Eigen::Vector3d& joint_axis(int joint) const { return axes_[joint]; }
  /// The links' collision geometry: one capsule per `<collision>` element (sphere, box or
  /// cylinder; meshes are skipped) of the links on the chain, in frame order.
  const std::vector<LinkCapsule>& capsules() const { return capsules_; }
  /// Every `<collision>` element of the links on the chain (meshes included), in frame order and
  /// in the URDF's order within a link: what a physics engine builds the links' shapes from.
  const std::vector<LinkCollision>& collisions() const { return collisions_; }
  /// The `<inertial>` of frame f's link, empty when the URDF gives none.
  const std::optional<LinkInertial>& inertial(int frame) const { return inertials_[frame]; }

 private:
  SerialChain() = default;
  // source names the URDF in error messages (a path, or "<urdf string>").
  static SerialChain parse(const std::string& xml, const std::string& source,
                           const std::string& base_link, const std::string& tip_link);

  std::vector<std::string> frame_names_;
  std::vector<Eigen::Isometry3d> X_PF_;
  std::vector<int> frame_joint_;
  std::vector<std::string> joint_names_;
  std::vector<int> joint_frame_;
  std::vector<Eigen::Vector3d> axes_;
  std::vector<JointLimits> limits_;
  std::vector<LinkCapsule> capsules_;
  std::vector<LinkCollision> collisions_;
  std::vector<std::optional<LinkInertial>> inertials_;
  Eigen::VectorXd lower_;
  Eigen::VectorXd upper_;
  Eigen::VectorXd velocity_;
};

}  // namespace dmpfield
