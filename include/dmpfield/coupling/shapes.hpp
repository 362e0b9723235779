// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Obstacles of real shape (issue 18): sphere, box, capsule and plane (a half-space), their
/// signed distance and outward normal at a point (what the flange's fields act on), and the
/// distance from a segment (a link capsule's axis) to them (what the whole-arm avoidance
/// constrains). 3-D, world frame, m. EQUATIONS.md, "Shapes", gives every formula.
///
/// Every function here allocates nothing, never throws and returns finite values for finite
/// inputs and a valid Shape (Shape::is_valid()).
#pragma once

#include <Eigen/Core>

namespace dmpfield {

/// Which solid a Shape is.
enum class ShapeKind {
  kSphere,   ///< centre, radius
  kBox,      ///< centre, rotation, half_extents
  kCapsule,  ///< centre, rotation (its axis the local z), radius, half_length
  kPlane,    ///< centre (a point on the plane), normal (outward); the solid is the half-space
             ///< behind it, {x : normal . (x - centre) <= 0}
};

/// "sphere", "box", "capsule", "plane".
const char* to_string(ShapeKind kind);

/// The rotation of roll, pitch, yaw (rad) about the fixed axes x, y, z, R = Rz(yaw) Ry(pitch)
/// Rx(roll) (URDF's rpy): the one convention of the configs' `rpy`, obstacle-send's --rpy, sim.yaml
/// and the Python bindings (EQUATIONS.md, "Shapes").
Eigen::Matrix3d rotation_of_rpy(double roll, double pitch, double yaw);

/// One convex solid: a core (a point, a segment, a box or a half-space) dilated by `radius`, so
/// that one margin (a clearance, a link's radius) is added the same way to every shape. Units m;
/// rotation maps the shape's local frame to the world.
struct Shape {
  ShapeKind kind = ShapeKind::kSphere;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< box, capsule; orthonormal, det 1
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  ///< box, each > 0
  /// sphere (>= 0), capsule (> 0); box and plane (>= 0): the rounding of the box's edges, the
  /// plane's offset along its normal (0: the box, the plane)
  double radius = 0.0;
  double half_length = 0.0;                           ///< capsule, >= 0
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< plane, unit

  /// True when every entry is finite and the kind's parameters are in range (above), the
  /// rotation orthonormal with det 1 and the plane's normal unit, each to 1e-9.
  bool is_valid() const;
};

/// The signed distance from x to the shape's surface (negative inside), the outward unit normal
/// there (the gradient of the signed distance at x, where it has one; at a point where it has
/// none, such as a box's centre, one of the directions of steepest ascent) and the surface point
/// nearest to x (x - distance * normal).
/// The normal's derivative, what a field needs for its gradient, is
///   dn/dx = curvature (I - n n^T - axis axis^T):
/// curvature is 1 / the distance from x to the core's nearest point when that is a point (the
/// sphere's centre, a capsule's end, a box's vertex: axis zero) or on a line (a capsule's axis, a
/// box's edge: axis that line's unit direction), 0 where n is constant (a box's face regions, the
/// inside of a box's core, a plane).
struct SurfaceDistance {
  double distance = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double curvature = 0.0;                          ///< 1/m, >= 0
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();  ///< unit or zero
};

/// The signed distance of x to shape (EQUATIONS.md, "Shapes").
SurfaceDistance surface_distance(const Shape& shape, const Eigen::Vector3d& x);

/// The distance from the segment [a, b] to the shape: the smallest signed distance of a point of
/// the segment (negative when the segment enters the solid: then the depth of its deepest
/// point), the segment's point where it is reached and the shape's normal there. Exact (closed
/// forms: segment-segment for the capsule, endpoints and edges for the box, endpoints for the
/// plane) for a segment outside the solid; inside a box, the deepest point to 1e-9 m of the
/// segment's length (a golden-section search: the signed distance of a convex solid is convex).
struct SegmentDistance {
  double distance = 0.0;
  double t = 0.0;  ///< the segment's point a + t (b - a), t in [0, 1]
  Eigen::Vector3d on_segment = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< the shape's outward normal there
};

/// The distance from the segment [a, b] (a == b allowed: a point) to shape.
SegmentDistance segment_distance(const Shape& shape, const Eigen::Vector3d& a,
                                 const Eigen::Vector3d& b);

/// Closest points of the segments [p0, p1] and [q0, q1]: s and t in [0, 1] such that
/// |p0 + s (p1 - p0) - q0 - t (q1 - q0)| is smallest (for parallel segments, one such pair).
/// Returns that distance.
double segment_segment(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                       const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, double* s, double* t);

}  // namespace dmpfield
