// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/kinematics/link_capsule.hpp"

#include <algorithm>
#include <cmath>

namespace dmpfield {

Eigen::Vector3d closest_point_on_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                         const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  if (!(length2 > 0.0)) return a;
  return a + std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) * ab;
}

CapsuleSphereContact capsule_sphere_contact(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                            double capsule_radius, const Eigen::Vector3d& c,
                                            double r) {
  CapsuleSphereContact contact;
  contact.point = closest_point_on_segment(a, b, c);
  const Eigen::Vector3d d = contact.point - c;
  const double length = d.norm();
  if (length > 1e-12) {
    contact.normal = d / length;
  } else {
    // c on the axis: any direction normal to the segment separates them as fast as any other.
    const Eigen::Vector3d axis = b - a;
    const Eigen::Vector3d trial = std::fabs(axis.x()) < std::fabs(axis.z())
                                      ? Eigen::Vector3d::UnitX()
                                      : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d normal = axis.cross(trial);
    contact.normal =
        normal.norm() > 1e-12 ? Eigen::Vector3d(normal.normalized()) : Eigen::Vector3d::UnitZ();
  }
  contact.distance = length - capsule_radius - r;
  return contact;
}

CapsuleSphereContact capsule_shape_contact(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                           double capsule_radius, const Shape& shape) {
  if (shape.kind == ShapeKind::kSphere) {
    return capsule_sphere_contact(a, b, capsule_radius, shape.centre, shape.radius);
  }
  const SegmentDistance s = segment_distance(shape, a, b);
  CapsuleSphereContact contact;
  contact.distance = s.distance - capsule_radius;
  contact.point = s.on_segment;
  contact.normal = s.normal;
  return contact;
}

}  // namespace dmpfield
