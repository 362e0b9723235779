// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/kinematics/arm_overlap.hpp"

#include <cmath>
#include <cstdio>

#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/link_capsule.hpp"

namespace dmpfield {

ArmOverlap arm_overlap(const SerialChain& chain, const ChainData& data,
                       const Eigen::Vector3d& centre, double radius) {
  Shape sphere;
  sphere.centre = centre;
  sphere.radius = radius;
  return arm_overlap(chain, data, sphere);
}

ArmOverlap arm_overlap(const SerialChain& chain, const ChainData& data, const Shape& shape) {
  ArmOverlap overlap;
  if (!shape.is_valid()) return overlap;
  double deepest = 0.0;
  // The links no joint moves (the base) stand on the table or against the wall they are mounted
  // on: a shape other than a sphere may touch them.
  const int first_frame =
      shape.kind == ShapeKind::kSphere || chain.num_joints() == 0 ? 0 : chain.joint_frame(0);
  for (const LinkCapsule& capsule : chain.capsules()) {
    if (capsule.frame < first_frame) continue;
    const Eigen::Isometry3d& X_WL = frame_pose(data, capsule.frame);
    const double distance =
        capsule_shape_contact(X_WL * capsule.a, X_WL * capsule.b, capsule.radius, shape).distance;
    if (distance < deepest) {
      deepest = distance;
      overlap.frame = capsule.frame;
    }
  }
  overlap.depth = -deepest;
  return overlap;
}

std::string describe(const SerialChain& chain, const ArmOverlap& overlap) {
  char depth[32];
  std::snprintf(depth, sizeof(depth), "%.3g", overlap.depth);
  return "overlaps " + chain.frame_name(overlap.frame) + " by " + depth +
         " m at the arm's current pose (a new obstacle must not start inside the arm)";
}

}  // namespace dmpfield
