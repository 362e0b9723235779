// SPDX-License-Identifier: BSD-3-Clause
// Small conversions shared by the files of ArmSimulator (arm_simulator.cpp, arm_world.cpp,
// arm_contacts.cpp) and the ODE geoms of the obstacles' shapes. Private to the simulator core.
#pragma once

#include <cstdio>
#include <string>

#include <ode/ode.h>
#include <Eigen/Core>

#include "dmpfield/coupling/shapes.hpp"

namespace dmpfield::sim {

inline Eigen::Vector3d to_eigen(const dReal* v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

// R (orthonormal) as ODE's 3x4 row-major rotation.
inline void to_ode(const Eigen::Matrix3d& R, dMatrix3 out) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out[i * 4 + j] = R(i, j);
    out[i * 4 + 3] = 0.0;
  }
}

// value as printf's %g, for messages.
inline std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

// The kinds of ShapeKind, in the order of its enumerators (index = static_cast<int>(kind)).
constexpr int kShapeKinds = 4;

// A box as ODE's convex polyhedron (dCreateConvex: 6 planes, 8 points, 6 quadrilaterals, local
// frame), whose arrays ODE reads in place: it must outlive its geom and not move. A box is a
// convex geom rather than ODE's own box because ODE's cylinder-box test (dCollideCylinderBox)
// finds no contact for a thin box through or into a cylinder (a 2 x 2 x 40 cm stick across a
// link of 7.5 cm radius, measured with ODE 0.16.2), while the convex-cylinder test (libccd's MPR)
// does.
struct ConvexBox {
  dReal planes[6 * 4];  // a, b, c, d of a x + b y + c z = d, outward unit normals
  dReal points[8 * 3];  // point i: (+-x, +-y, +-z), bit k of i the sign of axis k
  unsigned polygons[6 * 5];
  void set(const Eigen::Vector3d& half_extents);  // the points and planes of that box
};

// A geom without a body for a shape of `kind` in space, disabled, with placeholder sizes (set by
// place_shape_geom): dCreateSphere, a convex box (on `box`'s arrays), dCreateCapsule (axis: local
// z) or dCreatePlane (not placeable).
dGeomID create_shape_geom(dSpaceID space, ShapeKind kind, ConvexBox* box);

// Sets the geom made by create_shape_geom(space, shape.kind, box) to shape (valid, within the
// simulator's bounds; arm_simulator.hpp): a sphere's radius; a box's half-extents + radius (a
// rounded box as the box around it), by rewriting box's arrays in place (no allocation: ODE's
// dGeomSetConvex would rebuild its edges); a capsule's radius and length 2 half_length; a plane's
// (a, b, c, d) = (n, n . centre + radius); and, but for a plane, its position and rotation (which
// also makes ODE recompute the geom's bounding box). Allocates nothing.
void place_shape_geom(dGeomID geom, const Shape& shape, ConvexBox* box);

}  // namespace dmpfield::sim
