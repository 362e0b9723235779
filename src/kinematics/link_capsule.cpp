// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/kinematics/link_capsule.hpp"

#include <algorithm>
#include <cmath>

namespace dmpfield {
namespace {

// The parameter t in [0, 1] of the point of the segment la + t (lb - la) nearest to the box
// |q_i| <= h_i (local coordinates), and its squared distance *g (0: the segment meets the box).
// The squared distance of a point q to the box is sum_i max(|q_i| - h_i, 0)^2; along the segment
// each term changes form only where q_i(t) = +-h_i, so between those (at most 6) parameters it is
// one quadratic in t, minimised in closed form on its interval (g is convex: the intervals'
// minima fall, then rise). Exact; ties keep the smallest t.
double nearest_to_box(const Eigen::Vector3d& la, const Eigen::Vector3d& lb,
                      const Eigen::Vector3d& h, double* g) {
  const Eigen::Vector3d d = lb - la;
  double breaks[8];
  int count = 0;
  breaks[count++] = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) continue;
    for (const double side : {-h[i], h[i]}) {
      const double t = (side - la[i]) / d[i];
      if (t > 0.0 && t < 1.0) breaks[count++] = t;
    }
  }
  breaks[count++] = 1.0;
  for (int i = 1; i < count; ++i) {  // insertion sort: at most 8 entries
    const double t = breaks[i];
    int j = i;
    for (; j > 0 && breaks[j - 1] > t; --j) breaks[j] = breaks[j - 1];
    breaks[j] = t;
  }
  double best_t = 0.0;
  double best = INFINITY;
  for (int k = 0; k + 1 < count; ++k) {
    const double t0 = breaks[k];
    const double t1 = breaks[k + 1];
    const double middle = 0.5 * (t0 + t1);
    // On this interval: g(t) = sum over the axes outside of (e_i + t d_i)^2.
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    Eigen::Vector3d slope = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
      const double q = la[i] + middle * d[i];
      if (q > h[i] || q < -h[i]) {
        e[i] = la[i] - (q > h[i] ? h[i] : -h[i]);
        slope[i] = d[i];
      }
    }
    const double A = slope.squaredNorm();
    const double t = A > 0.0 ? std::clamp(-e.dot(slope) / A, t0, t1) : t0;
    const double value = (e + t * slope).squaredNorm();
    if (value < best) {
      best = value;
      best_t = t;
    } else if (value > best) {
      break;  // g is convex: the intervals' minima only grow from here
    }
  }
  *g = best;
  return best_t;
}

}  // namespace

CapsuleSphereContact capsule_shape_contact(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                           double capsule_radius, const Shape& shape) {
  if (shape.kind == ShapeKind::kSphere) {
    return capsule_sphere_contact(a, b, capsule_radius, shape.centre, shape.radius);
  }
  if (shape.kind == ShapeKind::kBox) {
    // The axis outside the box's core: the piecewise quadratic above (the same distance as
    // segment_distance's endpoints and 12 edges, with one signed distance instead of 14);
    // through it, the deepest point by segment_distance's golden section.
    const Eigen::Vector3d la = shape.rotation.transpose() * (a - shape.centre);
    const Eigen::Vector3d lb = shape.rotation.transpose() * (b - shape.centre);
    double g = 0.0;
    const double t = nearest_to_box(la, lb, shape.half_extents, &g);
    if (g > 0.0) {
      CapsuleSphereContact contact;
      contact.point = a + t * (b - a);
      const SurfaceDistance s = surface_distance(shape, contact.point);
      contact.distance = s.distance - capsule_radius;
      contact.normal = s.normal;
      return contact;
    }
  }
  const SegmentDistance s = segment_distance(shape, a, b);
  CapsuleSphereContact contact;
  contact.distance = s.distance - capsule_radius;
  contact.point = s.on_segment;
  contact.normal = s.normal;
  return contact;
}

}  // namespace dmpfield
