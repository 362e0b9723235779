// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Collision geometry of a chain's links as capsules (a segment swept by a sphere), read from the
/// URDF's `<collision>` elements, and the closest points between a capsule and a sphere. One
/// definition for the planner's whole-arm avoidance and the simulator's arm clearance
/// (EQUATIONS.md, "Whole-arm avoidance"). Units: m.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "dmpfield/coupling/shapes.hpp"

namespace dmpfield {

/// A capsule fixed in a chain frame: the points within `radius` of the segment a-b (a, b in the
/// frame). A URDF cylinder of radius r and length l along its z becomes the capsule of radius r on
/// its axis (it contains the cylinder: the ends are rounded); a sphere a capsule with a == b; a
/// box the sphere that bounds it. Mesh geometries have no capsule.
struct LinkCapsule {
  int frame = 0;                                ///< SerialChain frame of the link
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  ///< m, segment start, in the frame
  Eigen::Vector3d b = Eigen::Vector3d::Zero();  ///< m, segment end, in the frame
  double radius = 0.0;                          ///< m, >= 0
};

/// The closest points between a capsule (segment a-b, radius) and a sphere (centre c, radius r),
/// all in one frame.
struct CapsuleSphereContact {
  double distance;        ///< m, between the surfaces; negative when they overlap
  Eigen::Vector3d point;  ///< the point of the segment closest to c
  /// Unit, from c toward `point`: moving the capsule along it increases the distance. When c lies
  /// on the segment, a direction normal to it.
  Eigen::Vector3d normal;
};

/// The point of segment a-b closest to p (a when a == b). No allocation. Inline (the whole-arm
/// avoidance calls it once per close pair).
inline Eigen::Vector3d closest_point_on_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  if (!(length2 > 0.0)) return a;
  return a + std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) * ab;
}

/// Distance and closest points of the capsule (a, b, capsule_radius) and the sphere (c, r), all in
/// one frame (m). No allocation; finite for finite inputs. Inline, as
/// closest_point_on_segment.
inline CapsuleSphereContact capsule_sphere_contact(const Eigen::Vector3d& a,
                                                   const Eigen::Vector3d& b, double capsule_radius,
                                                   const Eigen::Vector3d& c, double r) {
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

/// Distance and closest points of the capsule (a, b, capsule_radius) and a shape, all in one frame
/// (m): shapes.hpp's segment_distance less capsule_radius; `point` the segment's point where it is
/// reached, `normal` the shape's outward normal there. For a sphere, capsule_sphere_contact's
/// numbers exactly. Precondition: shape.is_valid(). No allocation.
CapsuleSphereContact capsule_shape_contact(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                           double capsule_radius, const Shape& shape);

}  // namespace dmpfield
