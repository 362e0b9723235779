// SPDX-License-Identifier: BSD-3-Clause
// Every coupling method on the surface of a box, capsule or plane (issue 18; EQUATIONS.md,
// "Shapes in the fields"): C == -grad U against central differences of potential() for the
// gradient fields, the distance and normal the fields use against a brute-force sampler of the
// solid's core (rounded boxes and shifted planes included), every method pushing outward, a 3-D
// DMP at a box face never entering it, a capsule of no length acting as the sphere, the obstacle
// set's clearance as the exact Minkowski sum, and no allocation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "allocation_counter.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"
#include "dmpfield/coupling/obstacle_set.hpp"
#include "dmpfield/coupling/shapes.hpp"
#include "dmpfield/demo/generators.hpp"
#include "dmpfield/dmp/discrete_dmp.hpp"
#include "test_support.hpp"

using namespace dmpfield;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

std::mt19937 rng(18u);

double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

Vector3d uniform_vector(double lo, double hi) {
  return Vector3d(uniform(lo, hi), uniform(lo, hi), uniform(lo, hi));
}

Eigen::Matrix3d random_rotation() {
  Eigen::Quaterniond q(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
  return q.normalized().toRotationMatrix();
}

constexpr ShapeKind kSolids[] = {ShapeKind::kBox, ShapeKind::kCapsule, ShapeKind::kPlane};
constexpr FieldType kFields[] = {FieldType::kStatic, FieldType::kDynamic, FieldType::kSteering,
                                 FieldType::kVolumetric, FieldType::kModulation};

// A random solid of `kind` near the origin with random field gains: a box rounded half of the
// time, a plane shifted along its normal half of the time, moving half of the time.
Obstacle random_solid(ShapeKind kind, FieldType field) {
  Obstacle o;
  o.position = uniform_vector(-0.3, 0.3);
  o.velocity = Vector3d::Zero();
  if (uniform(0, 1) < 0.5) o.velocity = uniform_vector(-0.5, 0.5);
  o.shape = kind;
  o.field = field;
  o.rotation = random_rotation();
  o.half_extents = uniform_vector(0.05, 0.3);
  o.half_length = uniform(0.0, 0.3);
  o.normal = uniform_vector(-1, 1).normalized();
  o.radius = kind == ShapeKind::kCapsule ? uniform(0.05, 0.2) : 0.0;
  if (kind != ShapeKind::kCapsule && uniform(0, 1) < 0.5) o.radius = uniform(0.02, 0.15);
  const double betas[] = {1.0, 2.0, 2.5, 3.7};
  o.beta = betas[std::uniform_int_distribution<int>(0, 3)(rng)];
  o.lambda = uniform(0.5, 10.0);
  o.eta = uniform(0.1, 3.0);
  o.influence = uniform(1.0, 2.5);
  o.volumetric_beta = betas[std::uniform_int_distribution<int>(0, 2)(rng)];
  o.volumetric_lambda = uniform(0.0, 10.0);
  o.volumetric_eta = uniform(0.5, 3.0);
  o.volumetric_gain = uniform(0, 1) < 0.5 ? 0.0 : uniform(0.1, 10.0);
  o.volumetric_decay = uniform(0.0, 3.0);
  o.modulation_tau = uniform(0.5, 5.0);
  o.modulation_reach = uniform(2.0, 8.0);
  o.validate();
  return o;
}

VectorXd coupling(const Obstacle& o, const VectorXd& x, const VectorXd& v) {
  VectorXd C = VectorXd::Zero(x.size());
  add_coupling(o, x, v, C);
  return C;
}

// -grad_x of f by central differences, step h.
template <typename F>
Vector3d minus_gradient(F&& f, const Vector3d& x, double h) {
  Vector3d out;
  for (int i = 0; i < 3; ++i) {
    Vector3d plus = x, minus = x;
    plus[i] += h;
    minus[i] -= h;
    out[i] = -(f(plus) - f(minus)) / (2.0 * h);
  }
  return out;
}

// True when x is at least `margin` away from every boundary between the regions of the solid's
// signed distance (a box's face, edge and vertex regions; a capsule's cylinder and caps), so that
// central differences with a small step do not straddle one.
bool away_from_region_boundaries(const Obstacle& o, const Vector3d& x, double margin) {
  if (o.shape == ShapeKind::kBox) {
    const Vector3d d = (o.rotation.transpose() * (x - o.position)).cwiseAbs() - o.half_extents;
    return (d.cwiseAbs().array() > margin).all();
  }
  if (o.shape == ShapeKind::kCapsule) {
    const double z = o.rotation.col(2).dot(x - o.position);
    return std::abs(std::abs(z) - o.half_length) > margin;
  }
  return true;
}

// The closest distance from x to a point set.
double nearest_sample(const std::vector<Vector3d>& samples, const Vector3d& x, Vector3d* point) {
  double best = INFINITY;
  for (const Vector3d& p : samples) {
    const double d = (x - p).norm();
    if (d < best) {
      best = d;
      *point = p;
    }
  }
  return best;
}

// Points of the solid's core about `spacing` apart: a box's faces (h), a capsule's axis segment,
// a patch of 1.6 m of a plane through its point. The solid is the core dilated by `radius`, so
// outside the core the signed distance is the distance to the nearest core point minus radius.
std::vector<Vector3d> core_samples(const Obstacle& o, double spacing) {
  std::vector<Vector3d> points;
  if (o.shape == ShapeKind::kBox) {
    const Vector3d& h = o.half_extents;
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3;
      const int w = (axis + 2) % 3;
      const int nu = static_cast<int>(std::ceil(2 * h[u] / spacing));
      const int nw = static_cast<int>(std::ceil(2 * h[w] / spacing));
      for (int side = -1; side <= 1; side += 2) {
        for (int i = 0; i <= nu; ++i) {
          for (int j = 0; j <= nw; ++j) {
            Vector3d q;
            q[axis] = side * h[axis];
            q[u] = -h[u] + 2 * h[u] * i / nu;
            q[w] = -h[w] + 2 * h[w] * j / nw;
            points.push_back(o.position + o.rotation * q);
          }
        }
      }
    }
  } else if (o.shape == ShapeKind::kCapsule) {
    const int n = std::max(1, static_cast<int>(std::ceil(2 * o.half_length / spacing)));
    for (int i = 0; i <= n; ++i) {
      const double z = -o.half_length + 2 * o.half_length * i / n;
      points.push_back(o.position + z * o.rotation.col(2));
    }
  } else {
    const Vector3d e1 = o.normal.unitOrthogonal();
    const Vector3d e2 = o.normal.cross(e1);
    const int n = static_cast<int>(std::ceil(1.6 / spacing));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= n; ++j) {
        points.push_back(o.position + (-0.8 + 1.6 * i / n) * e1 + (-0.8 + 1.6 * j / n) * e2);
      }
    }
  }
  return points;
}

// Inside the core (where the sampler of the core's surface does not give the distance).
bool inside_core(const Obstacle& o, const Vector3d& x) {
  if (o.shape == ShapeKind::kBox) {
    return ((o.rotation.transpose() * (x - o.position)).cwiseAbs() - o.half_extents).maxCoeff() <
           0.0;
  }
  if (o.shape == ShapeKind::kPlane) return o.normal.dot(x - o.position) < 0.0;
  return false;
}

// The static field's |C| = eta (1/p - 1/p0) / p^2 is decreasing in p on (0, p0): p from |C| by
// bisection.
double static_distance(const Obstacle& o, double magnitude) {
  double lo = o.min_distance;
  double hi = o.influence;
  for (int k = 0; k < 200; ++k) {
    const double p = 0.5 * (lo + hi);
    const double here = o.eta * (1.0 / p - 1.0 / o.influence) / (p * p);
    (here > magnitude ? lo : hi) = p;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

// Static, dynamic and volumetric C == -grad U (central differences of potential(), step 1e-6 m)
// for boxes (rounded or not), capsules and planes (shifted or not), 150 random points each,
// outside the saturation (p > 2 min_distance, K > 0.05) and the cos theta = 0 kink, 2 mm from
// any boundary between the regions of the distance.
static void gradient_fields_are_minus_the_gradient(void**) {
  constexpr int kWanted = 150;
  constexpr double h = 1e-6;
  double worst = 0.0;
  for (const ShapeKind kind : kSolids) {
    for (const FieldType field :
         {FieldType::kStatic, FieldType::kDynamic, FieldType::kVolumetric}) {
      int checked = 0;
      for (int attempt = 0; attempt < 200000 && checked < kWanted; ++attempt) {
        const Obstacle o = random_solid(kind, field);
        const Vector3d x = o.position + uniform_vector(-0.8, 0.8);
        const Vector3d v = uniform_vector(-1.5, 1.5);
        const SurfaceDistance s = surface_distance(obstacle_shape(o), x);
        if (!(s.distance > 2.0 * o.min_distance) || !away_from_region_boundaries(o, x, 2e-3)) {
          continue;
        }
        const Vector3d rel = v - o.velocity;
        // Away from the kink cos theta = 0 (theta the angle to the surface normal, for the
        // volumetric field too) and, for the volumetric field, its saturation.
        if (field != FieldType::kStatic && std::abs(s.normal.dot(rel) / rel.norm()) < 1e-3) {
          continue;
        }
        if (field == FieldType::kVolumetric && volumetric_isopotential(o, x) < 0.05) continue;
        const VectorXd C = coupling(o, x, v);
        if (!(C.norm() > 1e-9)) continue;
        const Vector3d expected = minus_gradient(
            [&](const Vector3d& y) { return potential(o, VectorXd(y), VectorXd(v)); }, x, h);
        const double error = (C - VectorXd(expected)).norm() / C.norm();
        worst = std::max(worst, error);
        if (!(error < 1e-5)) {
          fail_msg("%s %s: relative error %.3g at distance %.4g", to_string(kind), to_string(field),
                   error, s.distance);
        }
        ++checked;
      }
      ASSERT_NEAR(checked, kWanted, 0);
    }
  }
  std::printf("worst relative |C + grad U| / |C|: %.2e\n", worst);
}

// The fields' distance and normal are the solid's: surface_distance(Obstacle), nearest_obstacle
// and min_surface_distance against the nearest of the core's samples (2 mm apart) less the
// radius, and the static field's C: its direction the sampled normal (to the sampling's angular
// resolution) and its magnitude that of the sampled distance. Rounded boxes and shifted planes
// included.
static void fields_see_the_sampled_surface(void**) {
  constexpr double kSpacing = 0.002;
  double worst_distance = 0.0;
  double worst_normal = 0.0;
  int rounded = 0;
  for (const ShapeKind kind : kSolids) {
    for (int shape_case = 0; shape_case < 8; ++shape_case) {
      Obstacle o = random_solid(kind, FieldType::kStatic);
      o.eta = 1.0;
      o.influence = 2.0;
      if (o.radius > 0.0 && kind != ShapeKind::kCapsule) ++rounded;
      const std::vector<Vector3d> samples = core_samples(o, kSpacing);
      for (int k = 0; k < 25; ++k) {
        const Vector3d x = o.position + uniform_vector(-0.6, 0.6);
        Vector3d nearest_point = Vector3d::Zero();
        double core = nearest_sample(samples, x, &nearest_point);
        if (kind == ShapeKind::kPlane) {  // the patch is finite; the plane is not
          core = o.normal.dot(x - o.position);
          nearest_point = x - core * o.normal;
          core = std::abs(core);
        }
        const double distance = surface_distance(o, x);
        if (inside_core(o, x)) {
          assert_true(distance < 0.0);
          continue;
        }
        const double sampled = core - o.radius;
        worst_distance = std::max(worst_distance, std::abs(distance - sampled));
        ASSERT_BELOW(std::abs(distance - sampled), kSpacing);
        ASSERT_NEAR(min_surface_distance(&o, 1, x), distance, 0.0);
        // The static field along the sampled normal, with the sampled distance.
        if (!(sampled > 0.05 && sampled < 1.5)) continue;
        const Vector3d C = coupling(o, x, Vector3d::Zero());
        const Vector3d normal = (x - nearest_point).normalized();
        const double angle_error = (C.normalized() - normal).norm();
        worst_normal = std::max(worst_normal, angle_error);
        ASSERT_BELOW(angle_error, 1.5 * kSpacing / core);
        ASSERT_NEAR(static_distance(o, C.norm()), sampled, kSpacing);
      }
    }
  }
  assert_true(rounded >= 4);
  // nearest_obstacle picks by the solid's distance: a box nearer than a sphere whose centre is.
  Obstacle box;
  box.position = Vector3d(0.5, 0, 0);
  box.velocity = Vector3d::Zero();
  box.shape = ShapeKind::kBox;
  box.half_extents = Vector3d(0.4, 0.1, 0.1);
  Obstacle sphere = box;
  sphere.shape = ShapeKind::kSphere;
  sphere.position = Vector3d(-0.3, 0, 0);
  sphere.radius = 0.1;
  const Obstacle both[2] = {sphere, box};
  ASSERT_NEAR(nearest_obstacle(both, 2, Vector3d(0.0, 0.0, 0.0)), 1, 0);  // 0.1 m to the box
  ASSERT_NEAR(min_surface_distance(both, 2, Vector3d(0.0, 0.0, 0.0)), 0.1, 1e-15);
  std::printf("worst |distance - sampled|: %.2e m, worst normal error %.2e (spacing %.3f m)\n",
              worst_distance, worst_normal, kSpacing);
}

// Every method pushes outward when approaching: C . n >= 0 (n the solid's outward normal at x)
// for each shape, at random points outside it and up to 5 cm inside, and relative velocities toward
// it; and some C is not zero, for each pair.
static void every_method_pushes_outward(void**) {
  for (const ShapeKind kind : kSolids) {
    for (const FieldType field : kFields) {
      int acting = 0;
      for (int trial = 0; trial < 2000; ++trial) {
        const Obstacle o = random_solid(kind, field);
        const Vector3d x = o.position + uniform_vector(-0.6, 0.6);
        const SurfaceDistance s = surface_distance(obstacle_shape(o), x);
        if (!(s.distance > -0.05)) continue;  // outside, and inside to 5 cm
        Vector3d v = o.velocity + uniform_vector(-1.5, 1.5);
        if ((v - o.velocity).dot(s.normal) > 0.0) v = 2.0 * o.velocity - v;  // approaching
        const VectorXd C = coupling(o, x, v);
        assert_true(C.allFinite());
        const double outward = C.dot(VectorXd(s.normal));
        if (!(outward >= -1e-12 * (1.0 + C.norm()))) {
          fail_msg("%s %s: C . n = %.6g, |C| = %.6g at distance %.4g", to_string(kind),
                   to_string(field), outward, C.norm(), s.distance);
        }
        if (C.norm() > 0.0) ++acting;
      }
      if (!(acting > 100)) fail_msg("%s %s: acting %d", to_string(kind), to_string(field), acting);
    }
  }
}

// A 3-D DMP (min_accel demonstration of 1.5 s, rolled out for 2 s) aimed head-on at a box face
// (normal along the path, 3 cm off the face's centre, the goal behind the box): with every method
// the point never enters the box; static, dynamic and volumetric hold it in front of the face
// (they brake, as for a sphere met head on), steering turns it off, modulation goes round.
static void head_on_at_a_box_face_never_enters(void**) {
  Obstacle box;
  box.position = Vector3d(0.0, 0.0, 0.0);
  box.velocity = Vector3d::Zero();
  box.shape = ShapeKind::kBox;
  box.half_extents = Vector3d(0.1, 0.2, 0.15);
  box.rotation = Eigen::AngleAxisd(0.3, Vector3d::UnitX()).toRotationMatrix();
  const VectorXd start = Vector3d(-0.6, 0.03, 0.02);
  const VectorXd goal = Vector3d(0.6, 0.03, 0.02);
  DmpParameters parameters;
  parameters.alpha_z = 50.0;
  parameters.n_basis = 50;
  const Trajectory demo =
      min_accel_trajectory(start, goal, VectorXd::Zero(3), VectorXd::Zero(3), 1.5, 0.001);
  const DiscreteDmp dmp(parameters, demo);
  for (const FieldType field : kFields) {
    Obstacle o = box;
    o.field = field;
    o.modulation_tau = 1.5;
    // Steering: in front of a face the direction to the box is the face's normal wherever the
    // point is, and at the paper's gains (gamma 1000, beta 20/pi) the turn of at most about
    // 1/beta is undone by the goal's spring: the point passes through the box (clearance
    // -0.0998 m; EQUATIONS.md). Stronger and wider: gamma 8000, beta 5/pi.
    o.gamma = 8000.0;
    o.steering_beta = 5.0 / 3.14159265358979323846;
    // Modulation: the turn leads off the face away from the box's centre, but once the DMP's
    // velocity is tangent its goal's spring pulls it back along the face to the goal's
    // projection; at k = 200 the point is held there, 1.1 mm inside the box (EQUATIONS.md). At
    // k = 500 it gets round.
    o.modulation_gain = 500.0;
    o.validate();
    DiscreteDmpRollout rollout(dmp);
    VectorXd C = VectorXd::Zero(3);
    double clearance = INFINITY;
    double lateral = 0.0;
    for (int k = 0; k < 2000; ++k) {
      const VectorXd& y = rollout.position();
      clearance = std::min(clearance, surface_distance(o, y));
      lateral = std::max(lateral, (y - start).tail<2>().norm());
      obstacle_coupling(&o, 1, y, rollout.velocity(), C, rollout.goal());
      assert_true(C.allFinite());
      assert_true(rollout.step(0.001, C) == Status::kOk);
    }
    std::printf("%-10s clearance %.4f m, largest lateral offset %.3f m, end x %.3f m\n",
                to_string(field), clearance, lateral, rollout.position()[0]);
    if (!(clearance > 0.0)) fail_msg("%s entered the box: %.4f m", to_string(field), clearance);
    if (field == FieldType::kModulation) assert_true(rollout.position()[0] > 0.5);  // past it
    if (field == FieldType::kModulation || field == FieldType::kSteering) {
      assert_true(lateral > 0.1);  // turned away, not only braked
    }
  }
}

// The modulation of a box, capsule or plane along straight lines from beyond its reach to near
// its surface: C = 0 beyond the reach (Gamma >= modulation_reach), and between close points C
// changes by no more than a Lipschitz bound (the normal turning at the rate of its curvature) or,
// where it changes more, spreads that change over 1000 sub-steps (no jump), away from the head-on
// points (where the tangent the turn leans to, EQUATIONS.md, is
// zero and its side flips, as a sphere's does across its head-on axis).
static void shaped_modulation_is_continuous_and_ends_at_its_reach(void**) {
  int checked = 0;
  int steep = 0;
  for (int trial = 0; trial < 3000 && checked < 100; ++trial) {
    const Obstacle o = random_solid(kSolids[trial % 3], FieldType::kModulation);
    const Vector3d v = o.velocity + uniform_vector(-2.0, 2.0);
    const double R = modulation_size(o);
    const Vector3d far =
        o.position + uniform_vector(-1.0, 1.0).normalized() * (1.5 * o.modulation_reach * R + 0.6);
    const SurfaceDistance s = surface_distance(obstacle_shape(o), far);
    if (!(modulation_gamma(o, far) >= o.modulation_reach)) continue;
    // Near the surface: the far point's nearest surface point, moved out by 0.2 of the margin.
    const Vector3d near =
        s.point + 0.02 * R * s.normal + 0.05 * R * uniform_vector(-1.0, 1.0).normalized();
    if (!(surface_distance(o, near) > 0.0)) continue;
    const int steps = 10000;
    bool away_from_axis = true;
    const Vector3d w = (v - o.velocity).normalized();
    for (int i = 0; i <= steps && away_from_axis; ++i) {
      const Vector3d x = far + (near - far) * (static_cast<double>(i) / steps);
      const SurfaceDistance at = surface_distance(obstacle_shape(o), x);
      const Vector3d& n = at.normal;
      // The tangent of the turn: w_t + h (cos psi / (r . n)) r_t (a plane: w_t).
      const double inner = 1.0 + kModulationMargin;
      const double u =
          std::clamp((modulation_gamma(o, x) - inner) / (o.modulation_reach - inner), 0.0, 1.0);
      const double h = (1.0 - u) * (1.0 - u) * (1.0 + 2.0 * u);
      Vector3d tangent = w - w.dot(n) * n;
      const Vector3d r = (x - o.position).normalized();
      if (o.shape != ShapeKind::kPlane && -w.dot(n) > 0.0 && r.dot(n) > 0.0) {
        tangent += h * (-w.dot(n) / r.dot(n)) * (r - r.dot(n) * n);
      }
      away_from_axis = tangent.norm() > 0.1 && at.distance > 0.0;
    }
    if (!away_from_axis) continue;
    VectorXd previous = coupling(o, far, v);
    ASSERT_NEAR(previous.norm(), 0.0, 0.0);
    const double k = o.modulation_gain * o.modulation_tau;
    const double push = kModulationPush / o.modulation_tau;
    const double step = (near - far).norm() / steps;
    const double speed = (v - o.velocity).norm();
    for (int i = 1; i <= steps; ++i) {
      const Vector3d x = far + (near - far) * (static_cast<double>(i) / steps);
      const double curvature = surface_distance(obstacle_shape(o), x).curvature;
      const double bound =
          4.0 * k * ((10.0 / std::min(R, 0.05) + 10.0 * curvature) * speed + push) * step;
      const VectorXd C = coupling(o, x, v);
      assert_true(C.allFinite());
      if (modulation_gamma(o, x) >= o.modulation_reach) ASSERT_NEAR(C.norm(), 0.0, 0.0);
      if (!((C - previous).norm() <= bound)) {
        // Steep or a jump? Over 1000 sub-steps a jump stays in one of them; a steep continuous C
        // spreads its change over them.
        const Vector3d x0 = far + (near - far) * (static_cast<double>(i - 1) / steps);
        double largest = 0.0;
        VectorXd before = previous;
        for (int j = 1; j <= 1000; ++j) {
          const VectorXd Cj = coupling(o, x0 + (x - x0) * (j / 1000.0), v);
          largest = std::max(largest, (Cj - before).norm());
          before = Cj;
        }
        if (!(largest < 0.05 * (C - previous).norm())) {
          fail_msg("%s: jump %g (%g in one of 1000 sub-steps), bound %g, at Gamma %g (reach %g)",
                   to_string(o.shape), (C - previous).norm(), largest, bound,
                   modulation_gamma(o, x), o.modulation_reach);
        }
        ++steep;
      }
      previous = C;
    }
    ++checked;
  }
  std::printf("lines: %d, steps above the Lipschitz bound (refined, continuous): %d\n", checked,
              steep);
  ASSERT_NEAR(checked, 100, 0);
}

// Finite everywhere: every method and shape at points from the centre (0 m) to 1e150 m away and
// velocities from 0 to 1e150 m/s relative to the obstacle, 1e-300 included.
static void shaped_fields_are_finite_everywhere(void**) {
  const double scales[] = {0.0, 1e-300, 1e-8, 1.0, 1e150};
  for (const ShapeKind kind : kSolids) {
    for (const FieldType field : kFields) {
      for (int trial = 0; trial < 100; ++trial) {
        const Obstacle o = random_solid(kind, field);
        const Vector3d x = o.position + scales[trial % 5] * uniform_vector(-1.0, 1.0);
        const Vector3d v = o.velocity + scales[(trial / 5) % 5] * uniform_vector(-1.0, 1.0);
        assert_true(coupling(o, x, v).allFinite());
        assert_true(std::isfinite(potential(o, x, v)));
        assert_true(!std::isnan(surface_distance(o, x)));
      }
    }
  }
}

// A capsule of half length 0 is the sphere of its radius: every method gives the sphere's C and
// U (through the general path of the shapes) to rounding.
static void a_capsule_of_no_length_is_the_sphere(void**) {
  int acting = 0;
  for (const FieldType field : kFields) {
    for (int trial = 0; trial < 400; ++trial) {
      Obstacle capsule = random_solid(ShapeKind::kCapsule, field);
      capsule.half_length = 0.0;
      Obstacle sphere = capsule;
      sphere.shape = ShapeKind::kSphere;
      const Vector3d x = capsule.position + uniform_vector(-0.8, 0.8);
      const Vector3d v = uniform_vector(-1.5, 1.5);
      const VectorXd a = coupling(sphere, x, v);
      const VectorXd b = coupling(capsule, x, v);
      ASSERT_NEAR((a - b).norm(), 0.0, 1e-9 * (1.0 + a.norm()));
      const double ua = potential(sphere, x, v);
      ASSERT_NEAR(potential(capsule, x, v), ua, 1e-9 * (1.0 + std::abs(ua)));
      ASSERT_NEAR(surface_distance(capsule, x), surface_distance(sphere, x), 1e-12);
      ASSERT_NEAR(volumetric_isopotential(capsule, x), volumetric_isopotential(sphere, x), 1e-9);
      if (a.norm() > 0.0) ++acting;
    }
  }
  assert_true(acting > 1000);
}

// The obstacle set adds clearance_radius to every shape's radius: the field's solid is the exact
// Minkowski sum of the obstacle and a ball of the clearance (its surface distance less the
// clearance everywhere outside), a box rounded by it, a plane moved along its normal.
static void clearance_is_the_minkowski_sum(void**) {
  constexpr double kClearance = 0.07;
  ObstacleSet set(3, kClearance);
  for (const ShapeKind kind : kSolids) set.add_permanent(random_solid(kind, FieldType::kDynamic));
  set.gather(0.0);
  ASSERT_NEAR(set.gathered(), 3, 0);
  for (int i = 0; i < 3; ++i) {
    const Obstacle& solid = set.obstacles()[i];
    const Obstacle& field = set.field_obstacles()[i];
    ASSERT_NEAR(field.radius, solid.radius + kClearance, 1e-15);
    assert_true(field.shape == solid.shape && field.is_valid());
    for (int k = 0; k < 200; ++k) {
      const Vector3d x = solid.position + uniform_vector(-0.6, 0.6);
      const double d = surface_distance(solid, x);
      if (d > 0.0) ASSERT_NEAR(surface_distance(field, x), d - kClearance, 1e-12);
    }
  }
}

// Nothing allocates: every method's coupling, the potentials, the distances, the isopotentials,
// with a goal (the clusters) and without.
static void shaped_fields_allocate_nothing(void**) {
  std::vector<Obstacle> obstacles;
  for (const ShapeKind kind : kSolids) {
    for (const FieldType field : kFields) obstacles.push_back(random_solid(kind, field));
  }
  const int n = static_cast<int>(obstacles.size());
  const VectorXd x = Vector3d(0.1, 0.2, 0.3);
  const VectorXd v = Vector3d(-0.4, 0.1, -0.2);
  const VectorXd goal = Vector3d(0.5, -0.5, 0.0);
  VectorXd C = VectorXd::Zero(3);
  double sink = 0.0;
  const std::size_t before = test::allocations();
  for (int k = 0; k < 20; ++k) {
    obstacle_coupling(obstacles.data(), n, x, v, C);
    obstacle_coupling(obstacles.data(), n, x, v, C, goal);
    for (const Obstacle& o : obstacles) {
      sink += potential(o, x, v) + surface_distance(o, x) + volumetric_isopotential(o, x) +
              modulation_gamma(o, x);
    }
    sink += min_surface_distance(obstacles.data(), n, x) + nearest_obstacle(obstacles.data(), n, x);
  }
  ASSERT_NEAR(static_cast<double>(test::allocations() - before), 0.0, 0.0);
  assert_true(std::isfinite(sink) && C.allFinite());
}

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(gradient_fields_are_minus_the_gradient),
    cmocka_unit_test(fields_see_the_sampled_surface),
    cmocka_unit_test(every_method_pushes_outward),
    cmocka_unit_test(head_on_at_a_box_face_never_enters),
    cmocka_unit_test(shaped_modulation_is_continuous_and_ends_at_its_reach),
    cmocka_unit_test(shaped_fields_are_finite_everywhere),
    cmocka_unit_test(a_capsule_of_no_length_is_the_sphere),
    cmocka_unit_test(clearance_is_the_minkowski_sum),
    cmocka_unit_test(shaped_fields_allocate_nothing))
// clang-format on
