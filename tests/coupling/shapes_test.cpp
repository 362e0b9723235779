// SPDX-License-Identifier: BSD-3-Clause
// Obstacles of real shape (issue 18; coupling/shapes.hpp): the signed distances and normals of
// spheres, boxes, capsules and planes against a brute-force sampler of their surfaces and finite
// differences, the normal's derivative (curvature and axis) against finite differences of the
// normal, and the segment distances (a link's axis against a shape) against a dense sampling of
// the segment, outside and inside; no allocation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "allocation_counter.hpp"
#include "dmpfield/coupling/shapes.hpp"
#include "test_support.hpp"

using namespace dmpfield;

namespace {

std::mt19937 random_engine(7);

double uniform(double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(random_engine);
}

Eigen::Vector3d uniform_vector(double lo, double hi) {
  return Eigen::Vector3d(uniform(lo, hi), uniform(lo, hi), uniform(lo, hi));
}

Eigen::Matrix3d random_rotation() {
  Eigen::Quaterniond q(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
  return q.normalized().toRotationMatrix();
}

Shape random_shape(ShapeKind kind) {
  Shape s;
  s.kind = kind;
  s.centre = uniform_vector(-0.3, 0.3);
  s.rotation = random_rotation();
  s.half_extents = uniform_vector(0.05, 0.3);
  s.radius = uniform(0.03, 0.2);
  s.half_length = uniform(0.0, 0.3);
  s.normal = uniform_vector(-1, 1).normalized();
  // A box's or plane's radius rounds or moves it (shapes.hpp): these are the plain solids.
  if (kind == ShapeKind::kBox || kind == ShapeKind::kPlane) s.radius = 0.0;
  return s;
}

// Points of the shape's surface about `spacing` apart (a plane: a patch of 1.6 m about its point).
std::vector<Eigen::Vector3d> surface_samples(const Shape& s, double spacing) {
  std::vector<Eigen::Vector3d> points;
  const double pi = 3.14159265358979323846;
  if (s.kind == ShapeKind::kBox) {
    const Eigen::Vector3d& h = s.half_extents;
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3;
      const int v = (axis + 2) % 3;
      const int nu = static_cast<int>(std::ceil(2 * h[u] / spacing));
      const int nv = static_cast<int>(std::ceil(2 * h[v] / spacing));
      for (int side = -1; side <= 1; side += 2) {
        for (int i = 0; i <= nu; ++i) {
          for (int j = 0; j <= nv; ++j) {
            Eigen::Vector3d q;
            q[axis] = side * h[axis];
            q[u] = -h[u] + 2 * h[u] * i / nu;
            q[v] = -h[v] + 2 * h[v] * j / nv;
            points.push_back(s.centre + s.rotation * q);
          }
        }
      }
    }
  } else if (s.kind == ShapeKind::kPlane) {
    const Eigen::Vector3d e1 = s.normal.unitOrthogonal();
    const Eigen::Vector3d e2 = s.normal.cross(e1);
    const int n = static_cast<int>(std::ceil(1.6 / spacing));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= n; ++j) {
        points.push_back(s.centre + (-0.8 + 1.6 * i / n) * e1 + (-0.8 + 1.6 * j / n) * e2);
      }
    }
  } else {
    // A sphere is a capsule of half length 0; the capsule's axis is the local z.
    const double half = s.kind == ShapeKind::kSphere ? 0.0 : s.half_length;
    const Eigen::Matrix3d rotation =
        s.kind == ShapeKind::kSphere ? Eigen::Matrix3d::Identity() : s.rotation;
    const int n_phi = std::max(8, static_cast<int>(std::ceil(2 * pi * s.radius / spacing)));
    const int n_z = static_cast<int>(std::ceil(2 * half / spacing));
    for (int k = 0; k < n_phi; ++k) {
      const double phi = 2 * pi * k / n_phi;
      for (int i = 0; i <= n_z && half > 0.0; ++i) {
        const double z = -half + 2 * half * i / std::max(n_z, 1);
        points.push_back(s.centre + rotation * Eigen::Vector3d(s.radius * std::cos(phi),
                                                               s.radius * std::sin(phi), z));
      }
      for (int j = 0; j <= n_phi / 4; ++j) {
        const double theta = 0.5 * pi * j / (n_phi / 4);  // from the equator to the pole
        for (int side = -1; side <= 1; side += 2) {
          const Eigen::Vector3d local(s.radius * std::cos(theta) * std::cos(phi),
                                      s.radius * std::cos(theta) * std::sin(phi),
                                      side * (half + s.radius * std::sin(theta)));
          points.push_back(s.centre + rotation * local);
        }
      }
    }
  }
  return points;
}

bool inside(const Shape& s, const Eigen::Vector3d& x) {
  switch (s.kind) {
    case ShapeKind::kSphere:
      return (x - s.centre).norm() < s.radius;
    case ShapeKind::kBox:
      return ((s.rotation.transpose() * (x - s.centre)).cwiseAbs() - s.half_extents).maxCoeff() <
             0.0;
    case ShapeKind::kCapsule: {
      const Eigen::Vector3d q = s.rotation.transpose() * (x - s.centre);
      const double z = std::clamp(q.z(), -s.half_length, s.half_length);
      return (q - Eigen::Vector3d(0, 0, z)).norm() < s.radius;
    }
    case ShapeKind::kPlane:
      return s.normal.dot(x - s.centre) < 0.0;
  }
  return false;
}

constexpr ShapeKind kKinds[] = {ShapeKind::kSphere, ShapeKind::kBox, ShapeKind::kCapsule,
                                ShapeKind::kPlane};

}  // namespace

// |distance| is the distance to the nearest sampled surface point (within the sampling's
// resolution), its sign says inside or outside, the returned point is on the surface, x minus
// distance times normal.
static void distances_match_a_surface_sampler(void**) {
  constexpr double kSpacing = 0.004;  // m
  double worst = 0.0;
  for (const ShapeKind kind : kKinds) {
    for (int shape_case = 0; shape_case < 6; ++shape_case) {
      const Shape s = random_shape(kind);
      assert_true(s.is_valid());
      const std::vector<Eigen::Vector3d> samples = surface_samples(s, kSpacing);
      for (int k = 0; k < 40; ++k) {
        const Eigen::Vector3d x = s.centre + uniform_vector(-0.5, 0.5);
        double nearest = INFINITY;
        for (const Eigen::Vector3d& p : samples) nearest = std::min(nearest, (x - p).norm());
        const SurfaceDistance d = surface_distance(s, x);
        if (kind == ShapeKind::kPlane) nearest = std::abs(s.normal.dot(x - s.centre));
        worst = std::max(worst, std::abs(std::abs(d.distance) - nearest));
        ASSERT_BELOW(std::abs(std::abs(d.distance) - nearest), kSpacing);
        assert_true(inside(s, x) == (d.distance < 0.0) || std::abs(d.distance) < 1e-12);
        ASSERT_BELOW(std::abs(surface_distance(s, d.point).distance), 1e-12);
        ASSERT_BELOW((x - d.distance * d.normal - d.point).norm(), 1e-12);
        ASSERT_NEAR(d.normal.norm(), 1.0, 1e-12);
      }
    }
  }
  std::printf("worst |distance| - sampled nearest: %.2e m (spacing %.3f m)\n", worst, kSpacing);
}

// The normal is the gradient of the signed distance (central differences, 1e-6 m), away from the
// few points where it has none (a box's inner diagonal planes, a capsule's axis).
static void normals_are_gradients(void**) {
  constexpr double h = 1e-6;
  int checked = 0;
  for (const ShapeKind kind : kKinds) {
    for (int shape_case = 0; shape_case < 6; ++shape_case) {
      const Shape s = random_shape(kind);
      for (int k = 0; k < 60; ++k) {
        const Eigen::Vector3d x = s.centre + uniform_vector(-0.5, 0.5);
        if (kind == ShapeKind::kBox) {
          const Eigen::Vector3d d =
              (s.rotation.transpose() * (x - s.centre)).cwiseAbs() - s.half_extents;
          if ((d.array() < 0.0).all()) {  // inside: skip points near two faces at once
            Eigen::Vector3d sorted = d;
            std::sort(sorted.data(), sorted.data() + 3);
            if (sorted[2] - sorted[1] < 1e-3) continue;
          }
        }
        if (kind == ShapeKind::kCapsule || kind == ShapeKind::kSphere) {
          if (std::abs(surface_distance(s, x).distance + s.radius) < 1e-3) continue;
        }
        Eigen::Vector3d gradient;
        for (int i = 0; i < 3; ++i) {
          Eigen::Vector3d e = Eigen::Vector3d::Zero();
          e[i] = h;
          gradient[i] =
              (surface_distance(s, x + e).distance - surface_distance(s, x - e).distance) / (2 * h);
        }
        ASSERT_BELOW((gradient - surface_distance(s, x).normal).norm(), 1e-6);
        ++checked;
      }
    }
  }
  assert_true(checked > 800);
}

// The normal's derivative: dn/dx = curvature (I - n n^T - axis axis^T) against central
// differences of the normal (1e-6 m), for every shape, boxes also rounded (radius > 0), at points
// 2 mm from any boundary between the regions of the distance (a box's face, edge and vertex
// regions and its inner diagonal planes, a capsule's cylinder and caps) and off a capsule's axis.
static void normal_derivatives_match_finite_differences(void**) {
  constexpr double h = 1e-6;
  constexpr double kMargin = 2e-3;
  int checked = 0;
  int curved = 0;
  int along_axis = 0;
  for (const ShapeKind kind : kKinds) {
    for (int shape_case = 0; shape_case < 8; ++shape_case) {
      Shape s = random_shape(kind);
      if (kind == ShapeKind::kBox && shape_case % 2 == 1) s.radius = uniform(0.02, 0.1);
      for (int k = 0; k < 80; ++k) {
        const Eigen::Vector3d x = s.centre + uniform_vector(-0.5, 0.5);
        if (kind == ShapeKind::kBox) {
          const Eigen::Vector3d d =
              (s.rotation.transpose() * (x - s.centre)).cwiseAbs() - s.half_extents;
          if ((d.cwiseAbs().array() < kMargin).any()) continue;
          Eigen::Vector3d sorted = d;
          std::sort(sorted.data(), sorted.data() + 3);
          if ((d.array() < 0.0).all() && sorted[2] - sorted[1] < kMargin) continue;
        }
        if (kind == ShapeKind::kCapsule) {
          const double z = s.rotation.col(2).dot(x - s.centre);
          if (std::abs(std::abs(z) - s.half_length) < kMargin) continue;
        }
        const SurfaceDistance at = surface_distance(s, x);
        if (kind != ShapeKind::kPlane && kind != ShapeKind::kBox &&
            at.distance + s.radius < 10 * kMargin) {
          continue;  // near a sphere's centre or a capsule's axis
        }
        Eigen::Matrix3d numeric;
        for (int j = 0; j < 3; ++j) {
          Eigen::Vector3d e = Eigen::Vector3d::Zero();
          e[j] = h;
          numeric.col(j) =
              (surface_distance(s, x + e).normal - surface_distance(s, x - e).normal) / (2 * h);
        }
        const Eigen::Matrix3d analytic =
            at.curvature * (Eigen::Matrix3d::Identity() - at.normal * at.normal.transpose() -
                            at.axis * at.axis.transpose());
        ASSERT_BELOW((numeric - analytic).norm(), 1e-5 * (1.0 + analytic.norm()));
        ASSERT_BELOW(std::abs(at.axis.dot(at.normal)), 1e-12);
        assert_true(at.axis.norm() == 0.0 || std::abs(at.axis.norm() - 1.0) < 1e-12);
        ++checked;
        if (at.curvature > 0.0) ++curved;
        if (at.axis.norm() > 0.0) ++along_axis;
      }
    }
  }
  std::printf("normal derivatives checked: %d (%d curved, %d with an axis)\n", checked, curved,
              along_axis);
  assert_true(checked > 1500 && curved > 400 && along_axis > 150);
}

// A segment's distance is the smallest signed distance of its points: against 20 001 samples of
// the segment, never above their minimum (by more than 1e-9 m) and never below it by more than
// half a sample's step (the signed distance is 1-Lipschitz). Random segments near and through
// every shape.
static void segment_distances_match_dense_sampling(void**) {
  int through = 0;
  for (const ShapeKind kind : kKinds) {
    for (int shape_case = 0; shape_case < 8; ++shape_case) {
      const Shape s = random_shape(kind);
      for (int k = 0; k < 40; ++k) {
        const Eigen::Vector3d a = s.centre + uniform_vector(-0.6, 0.6);
        const Eigen::Vector3d b =
            k % 5 == 0 ? a : Eigen::Vector3d(s.centre + uniform_vector(-0.6, 0.6));
        constexpr int kSamples = 20001;
        double sampled = INFINITY;
        for (int i = 0; i < kSamples; ++i) {
          const double t = static_cast<double>(i) / (kSamples - 1);
          sampled = std::min(sampled, surface_distance(s, a + t * (b - a)).distance);
        }
        const SegmentDistance d = segment_distance(s, a, b);
        const double step = (b - a).norm() / (kSamples - 1);
        ASSERT_BELOW(d.distance, sampled + 1e-9);
        assert_true(d.distance >= sampled - 0.5 * step - 1e-9);
        assert_true(d.t >= 0.0 && d.t <= 1.0);
        ASSERT_BELOW((a + d.t * (b - a) - d.on_segment).norm(), 1e-12);
        ASSERT_NEAR(surface_distance(s, d.on_segment).distance, d.distance, 1e-12);
        if (d.distance < 0.0) ++through;
      }
    }
  }
  std::printf("segments through a shape: %d\n", through);
  assert_true(through > 20);
}

// segment_segment against a 401 x 401 grid of both parameters, parallel and degenerate segments
// included.
static void segment_pairs_match_a_grid(void**) {
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p0 = uniform_vector(-1, 1);
    Eigen::Vector3d p1 = uniform_vector(-1, 1);
    const Eigen::Vector3d q0 = uniform_vector(-1, 1);
    Eigen::Vector3d q1 = uniform_vector(-1, 1);
    if (k % 4 == 1) q1 = q0 + 0.7 * (p1 - p0);  // parallel
    if (k % 4 == 2) p1 = p0;                    // a point
    if (k % 8 == 3) q1 = q0;                    // a point
    double s = -1.0;
    double t = -1.0;
    const double d = segment_segment(p0, p1, q0, q1, &s, &t);
    assert_true(s >= 0.0 && s <= 1.0 && t >= 0.0 && t <= 1.0);
    ASSERT_NEAR(d, (p0 + s * (p1 - p0) - q0 - t * (q1 - q0)).norm(), 1e-12);
    double grid = INFINITY;
    for (int i = 0; i <= 400; ++i) {
      for (int j = 0; j <= 400; ++j) {
        grid = std::min(grid, (p0 + i / 400.0 * (p1 - p0) - q0 - j / 400.0 * (q1 - q0)).norm());
      }
    }
    ASSERT_BELOW(d, grid + 1e-12);
    assert_true(d >= grid - 0.5 * ((p1 - p0).norm() + (q1 - q0).norm()) / 400.0);
  }
}

// Out-of-range parameters are refused by is_valid().
static void invalid_shapes_are_refused(void**) {
  Shape box;
  box.kind = ShapeKind::kBox;
  box.half_extents = Eigen::Vector3d(0.1, 0.2, 0.3);
  assert_true(box.is_valid());
  Shape bad = box;
  bad.half_extents.y() = 0.0;
  assert_false(bad.is_valid());
  bad = box;
  bad.rotation(0, 1) = 0.1;  // not orthonormal
  assert_false(bad.is_valid());
  bad = box;
  bad.rotation = -Eigen::Matrix3d::Identity();  // a reflection
  assert_false(bad.is_valid());
  bad = box;
  bad.centre.x() = NAN;
  assert_false(bad.is_valid());
  Shape capsule;
  capsule.kind = ShapeKind::kCapsule;
  capsule.radius = 0.05;
  capsule.half_length = 0.2;
  assert_true(capsule.is_valid());
  capsule.radius = 0.0;
  assert_false(capsule.is_valid());
  Shape plane;
  plane.kind = ShapeKind::kPlane;
  plane.normal = Eigen::Vector3d(0, 0, 2);
  assert_false(plane.is_valid());
  plane.normal = Eigen::Vector3d(0, 0, 1);
  assert_true(plane.is_valid());
  Shape sphere;
  sphere.radius = -0.1;
  assert_false(sphere.is_valid());
}

// Distances allocate nothing.
static void distances_allocate_nothing(void**) {
  std::vector<Shape> shapes;
  for (const ShapeKind kind : kKinds) shapes.push_back(random_shape(kind));
  const Eigen::Vector3d a(0.1, 0.2, 0.0);
  const Eigen::Vector3d b(-0.1, 0.0, 0.1);
  double sum = 0.0;
  const std::size_t before = dmpfield::test::allocations();
  for (const Shape& s : shapes) {
    sum += surface_distance(s, a).distance + segment_distance(s, a, b).distance;
  }
  assert_int_equal(dmpfield::test::allocations() - before, 0);
  assert_true(std::isfinite(sum));
}

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(distances_match_a_surface_sampler),
    cmocka_unit_test(normals_are_gradients),
    cmocka_unit_test(normal_derivatives_match_finite_differences),
    cmocka_unit_test(segment_distances_match_dense_sampling),
    cmocka_unit_test(segment_pairs_match_a_grid),
    cmocka_unit_test(invalid_shapes_are_refused),
    cmocka_unit_test(distances_allocate_nothing))
// clang-format on
