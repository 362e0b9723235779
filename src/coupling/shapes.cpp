// SPDX-License-Identifier: BSD-3-Clause
// Signed distances of points and segments to spheres, boxes, capsules and planes (shapes.hpp;
// EQUATIONS.md, "Shapes").
#include "dmpfield/coupling/shapes.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace dmpfield {
namespace {

constexpr double kTolerance = 1e-9;

double clamp01(double v) { return std::clamp(v, 0.0, 1.0); }

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// The point of [a, b] nearest to p, as its parameter t.
double nearest_on_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = b - a;
  const double dd = d.squaredNorm();
  return dd > 0.0 ? clamp01((p - a).dot(d) / dd) : 0.0;
}

// Distance from x to a ball of `radius` about centre, with the outward normal (the direction
// fallback when x is the centre).
SurfaceDistance ball(const Eigen::Vector3d& centre, double radius, const Eigen::Vector3d& x,
                     const Eigen::Vector3d& fallback) {
  SurfaceDistance s;
  const Eigen::Vector3d v = x - centre;
  const double norm = v.norm();
  s.normal = norm > 0.0 ? Eigen::Vector3d(v / norm) : fallback;
  s.distance = norm - radius;
  s.curvature = norm > 0.0 ? 1.0 / norm : 0.0;
  s.point = x - s.distance * s.normal;
  return s;
}

SurfaceDistance box(const Shape& shape, const Eigen::Vector3d& x) {
  const Eigen::Vector3d q = shape.rotation.transpose() * (x - shape.centre);
  const Eigen::Vector3d d = q.cwiseAbs() - shape.half_extents;
  SurfaceDistance s;
  Eigen::Vector3d n_local = Eigen::Vector3d::Zero();
  const int outside_axes = static_cast<int>((d.array() > 0.0).count());
  if (outside_axes > 0) {
    const Eigen::Vector3d outside = d.cwiseMax(0.0);
    const double norm = outside.norm();
    for (int i = 0; i < 3; ++i) n_local[i] = q[i] < 0.0 ? -outside[i] : outside[i];
    n_local /= norm;
    s.distance = norm;
    // Nearest to an edge (two axes out: n turns about the edge's direction) or a vertex (three).
    if (outside_axes >= 2) s.curvature = 1.0 / norm;
    if (outside_axes == 2) {
      int k = 0;
      d.minCoeff(&k);
      s.axis = shape.rotation.col(k);
    }
  } else {
    int k = 0;
    s.distance = d.maxCoeff(&k);
    n_local[k] = q[k] < 0.0 ? -1.0 : 1.0;
  }
  s.normal = shape.rotation * n_local;
  s.distance -= shape.radius;  // the rounded box: the core's distance less the rounding
  s.point = x - s.distance * s.normal;
  return s;
}

SurfaceDistance capsule(const Shape& shape, const Eigen::Vector3d& x) {
  const Eigen::Vector3d axis = shape.rotation.col(2);
  const Eigen::Vector3d a = shape.centre - shape.half_length * axis;
  const Eigen::Vector3d b = shape.centre + shape.half_length * axis;
  const double t = nearest_on_segment(a, b, x);
  SurfaceDistance s = ball(a + t * (b - a), shape.radius, x, shape.rotation.col(0));
  if (t > 0.0 && t < 1.0) s.axis = axis;  // on the cylinder: n does not turn along the axis
  return s;
}

// The segment [a, b] in a box (local coordinates, half-extents h): the parameter interval
// [t0, t1] inside it, false when the segment misses it (slab clipping).
bool clip_to_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& h,
                 double* t0, double* t1) {
  double lo = 0.0;
  double hi = 1.0;
  const Eigen::Vector3d d = b - a;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (std::abs(a[i]) > h[i]) return false;
      continue;
    }
    double enter = (-h[i] - a[i]) / d[i];
    double leave = (h[i] - a[i]) / d[i];
    if (enter > leave) std::swap(enter, leave);
    lo = std::max(lo, enter);
    hi = std::min(hi, leave);
    if (lo > hi) return false;
  }
  *t0 = lo;
  *t1 = hi;
  return true;
}

SegmentDistance at(const Shape& shape, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   double t) {
  SegmentDistance r;
  r.t = t;
  r.on_segment = a + t * (b - a);
  const SurfaceDistance s = surface_distance(shape, r.on_segment);
  r.distance = s.distance;
  r.normal = s.normal;
  return r;
}

SegmentDistance box_segment(const Shape& shape, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b) {
  const Eigen::Vector3d la = shape.rotation.transpose() * (a - shape.centre);
  const Eigen::Vector3d lb = shape.rotation.transpose() * (b - shape.centre);
  const Eigen::Vector3d& h = shape.half_extents;
  double t0 = 0.0;
  double t1 = 0.0;
  if (clip_to_box(la, lb, h, &t0, &t1)) {
    // Inside: the signed distance is convex along the segment; its minimum on [t0, t1].
    constexpr double kGolden = 0.6180339887498949;
    double lo = t0;
    double hi = t1;
    for (int k = 0; k < 80 && hi - lo > 1e-12; ++k) {
      const double m1 = hi - kGolden * (hi - lo);
      const double m2 = lo + kGolden * (hi - lo);
      if (at(shape, a, b, m1).distance <= at(shape, a, b, m2).distance) {
        hi = m2;
      } else {
        lo = m1;
      }
    }
    return at(shape, a, b, 0.5 * (lo + hi));
  }
  // Outside: the nearest pair has the box's point on a face (then an endpoint of the segment is
  // as near), an edge or a vertex: the endpoints and the segment's nearest points to the 12 edges.
  SegmentDistance best = at(shape, a, b, 0.0);
  const SegmentDistance end = at(shape, a, b, 1.0);
  if (end.distance < best.distance) best = end;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3;
    const int v = (axis + 2) % 3;
    for (int corner = 0; corner < 4; ++corner) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      p[u] = (corner & 1) ? h[u] : -h[u];
      p[v] = (corner & 2) ? h[v] : -h[v];
      Eigen::Vector3d q = p;
      p[axis] = -h[axis];
      q[axis] = h[axis];
      double s = 0.0;
      double t = 0.0;
      segment_segment(la, lb, p, q, &s, &t);
      const SegmentDistance c = at(shape, a, b, s);
      if (c.distance < best.distance) best = c;
    }
  }
  return best;
}

}  // namespace

Eigen::Matrix3d rotation_of_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

const char* to_string(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kSphere:
      return "sphere";
    case ShapeKind::kBox:
      return "box";
    case ShapeKind::kCapsule:
      return "capsule";
    case ShapeKind::kPlane:
      return "plane";
  }
  return "?";
}

bool Shape::is_valid() const {
  if (!finite(centre) || !rotation.allFinite() || !finite(half_extents) || !std::isfinite(radius) ||
      !std::isfinite(half_length) || !finite(normal)) {
    return false;
  }
  const bool rotation_ok =
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <=
          kTolerance &&
      std::abs(rotation.determinant() - 1.0) <= kTolerance;
  switch (kind) {
    case ShapeKind::kSphere:
      return radius >= 0.0;
    case ShapeKind::kBox:
      return rotation_ok && (half_extents.array() > 0.0).all() && radius >= 0.0;
    case ShapeKind::kCapsule:
      return rotation_ok && radius > 0.0 && half_length >= 0.0;
    case ShapeKind::kPlane:
      return std::abs(normal.norm() - 1.0) <= kTolerance && radius >= 0.0;
  }
  return false;
}

SurfaceDistance surface_distance(const Shape& shape, const Eigen::Vector3d& x) {
  switch (shape.kind) {
    case ShapeKind::kSphere:
      return ball(shape.centre, shape.radius, x, Eigen::Vector3d::UnitZ());
    case ShapeKind::kBox:
      return box(shape, x);
    case ShapeKind::kCapsule:
      return capsule(shape, x);
    case ShapeKind::kPlane: {
      SurfaceDistance s;
      s.normal = shape.normal;
      s.distance = shape.normal.dot(x - shape.centre) - shape.radius;
      s.point = x - s.distance * s.normal;
      return s;
    }
  }
  return {};
}

double segment_segment(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                       const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, double* s, double* t) {
  const Eigen::Vector3d d1 = p1 - p0;
  const Eigen::Vector3d d2 = q1 - q0;
  const Eigen::Vector3d r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  double sc = 0.0;
  double tc = 0.0;
  if (a > 0.0 && e > 0.0) {
    const double b = d1.dot(d2);
    const double c = d1.dot(r);
    const double denominator = a * e - b * b;  // >= 0; 0 for parallel segments
    sc = denominator > 1e-14 * a * e ? clamp01((b * f - c * e) / denominator) : 0.0;
    tc = (b * sc + f) / e;
    if (tc < 0.0) {
      tc = 0.0;
      sc = clamp01(-c / a);
    } else if (tc > 1.0) {
      tc = 1.0;
      sc = clamp01((b - c) / a);
    }
  } else if (a > 0.0) {
    sc = clamp01(-d1.dot(r) / a);
  } else if (e > 0.0) {
    tc = clamp01(f / e);
  }
  *s = sc;
  *t = tc;
  return (p0 + sc * d1 - q0 - tc * d2).norm();
}

SegmentDistance segment_distance(const Shape& shape, const Eigen::Vector3d& a,
                                 const Eigen::Vector3d& b) {
  switch (shape.kind) {
    case ShapeKind::kSphere:
      return at(shape, a, b, nearest_on_segment(a, b, shape.centre));
    case ShapeKind::kCapsule: {
      const Eigen::Vector3d axis = shape.rotation.col(2);
      double s = 0.0;
      double t = 0.0;
      segment_segment(a, b, shape.centre - shape.half_length * axis,
                      shape.centre + shape.half_length * axis, &s, &t);
      return at(shape, a, b, s);
    }
    case ShapeKind::kPlane: {
      const double da = shape.normal.dot(a - shape.centre);
      const double db = shape.normal.dot(b - shape.centre);
      return at(shape, a, b, db < da ? 1.0 : 0.0);
    }
    case ShapeKind::kBox:
      return box_segment(shape, a, b);
  }
  return {};
}

}  // namespace dmpfield
