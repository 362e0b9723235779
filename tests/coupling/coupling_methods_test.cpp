// SPDX-License-Identifier: BSD-3-Clause
// Tests of the steering field (Hoffmann et al. 2009) and the volumetric field (Ginesi et al.
// 2019/2021; EQUATIONS.md): their properties, the volumetric gradient against central finite
// differences of potential(), the head-on case, 2-D rollouts past an obstacle, and the outcome
// of a rollout (coupling/progress.hpp: reached, stalled, collided, a goal inside an obstacle).
#include <Eigen/Core>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "coupling/field_support.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"
#include "dmpfield/coupling/obstacle_set.hpp"
#include "dmpfield/coupling/progress.hpp"
#include "dmpfield/demo/generators.hpp"
#include "dmpfield/dmp/discrete_dmp.hpp"
#include "test_support.hpp"

#include "allocation_counter.hpp"

namespace {

using dmpfield::FieldType;
using dmpfield::FieldVector;
using dmpfield::Obstacle;
using dmpfield::test::coupling;
using dmpfield::test::numeric_coupling;
using dmpfield::test::point_obstacle;
using dmpfield::test::random_vector;
using dmpfield::test::uniform;
using Eigen::VectorXd;

constexpr double kPi = 3.14159265358979323846;

Obstacle steering_obstacle(std::mt19937& rng, int dimension) {
  Obstacle o = point_obstacle(random_vector(rng, dimension, 0.5), FieldType::kSteering);
  if (uniform(rng, 0.0, 1.0) < 0.5) o.radius = uniform(rng, 0.05, 0.6);
  if (uniform(rng, 0.0, 1.0) < 0.5) o.velocity = random_vector(rng, dimension, 0.8);
  if (uniform(rng, 0.0, 1.0) < 0.5) o.steering_decay = uniform(rng, 0.0, 3.0);
  o.validate();
  return o;
}

// The paper's magnitude with the head-on floor: gamma |v| phi exp(-beta phi) exp(-k p).
double steering_magnitude(const Obstacle& o, double speed, double phi, double p) {
  const double a = std::max(phi, dmpfield::kSteeringHeadOn);
  return o.gamma * speed * a * std::exp(-o.steering_beta * a) * std::exp(-o.steering_decay * p);
}

void steering_is_zero_when_moving_away(void**) {
  std::mt19937 rng(2009u);
  int checked = 0;
  for (int attempt = 0; attempt < 20000 && checked < 500; ++attempt) {
    const int dimension = 2 + attempt % 5;
    const Obstacle o = steering_obstacle(rng, dimension);
    const VectorXd x = random_vector(rng, dimension, 2.0);
    const VectorXd v = random_vector(rng, dimension, 1.5);
    if ((v - o.velocity).dot(x - o.position) < 0.0) continue;  // approaching
    ASSERT_NEAR(coupling(o, x, v).norm(), 0.0, 0.0);
    ++checked;
  }
  ASSERT_NEAR(checked, 500, 0);
}

void steering_is_normal_to_the_relative_velocity_and_points_away(void**) {
  std::mt19937 rng(1000u);
  int checked = 0;
  for (int attempt = 0; attempt < 20000 && checked < 500; ++attempt) {
    const int dimension = 2 + attempt % 5;
    const Obstacle o = steering_obstacle(rng, dimension);
    const VectorXd x = random_vector(rng, dimension, 2.0);
    const VectorXd v = random_vector(rng, dimension, 1.5);
    const VectorXd rel = v - o.velocity;
    const VectorXd d = x - o.position;
    if (!(rel.dot(d) < 0.0)) continue;
    const VectorXd C = coupling(o, x, v);
    assert_true(C.norm() > 0.0);
    ASSERT_NEAR(C.dot(rel) / (C.norm() * rel.norm()), 0.0, 1e-12);
    // Away from the obstacle's side: along the part of d normal to v_rel.
    const VectorXd normal = d - d.dot(rel) / rel.squaredNorm() * rel;
    assert_true(C.dot(normal) >= 0.0);
    // The magnitude is the paper's for the angle phi between v_rel and o - x.
    const double phi = std::atan2(normal.norm(), -d.dot(rel) / rel.norm());
    const double p = std::max(d.norm() - o.radius, o.min_distance);
    ASSERT_NEAR(C.norm() / steering_magnitude(o, rel.norm(), phi, p), 1.0, 1e-9);
    ++checked;
  }
  ASSERT_NEAR(checked, 500, 0);
}

void steering_magnitude_rises_to_one_over_beta_then_falls(void**) {
  Obstacle o = point_obstacle(VectorXd::Zero(2), FieldType::kSteering);
  double previous = 0.0;
  const double peak = 1.0 / o.steering_beta;
  for (double phi = 0.02; phi < kPi / 2.0; phi += 0.01) {
    // x on the unit circle, moving at 1 m/s at the angle phi to the direction to o.
    const VectorXd x = (VectorXd(2) << -1.0, 0.0).finished();
    const VectorXd v = (VectorXd(2) << std::cos(phi), std::sin(phi)).finished();
    const double magnitude = coupling(o, x, v).norm();
    ASSERT_NEAR(magnitude, o.gamma * phi * std::exp(-o.steering_beta * phi), 1e-9 * o.gamma);
    if (phi < peak - 0.01) assert_true(magnitude > previous);
    if (phi > peak + 0.01) assert_true(magnitude < previous);
    previous = magnitude;
  }
}

void steering_is_finite_everywhere(void**) {
  std::mt19937 rng(7u);
  const double tiny = 1e-300;
  const double huge = 1e150;
  for (int dimension = 1; dimension <= dmpfield::kMaxFieldDimension; ++dimension) {
    for (int trial = 0; trial < 200; ++trial) {
      const Obstacle o = steering_obstacle(rng, dimension);
      const double scales[] = {0.0, tiny, 1e-8, 1.0, huge};
      const double xs = scales[trial % 5];
      const double vs = scales[(trial / 5) % 5];
      const VectorXd x = o.position + xs * random_vector(rng, dimension, 1.0);
      const VectorXd v = o.velocity + vs * random_vector(rng, dimension, 1.0);
      const VectorXd C = coupling(o, x, v);
      assert_true(C.allFinite());
    }
  }
  // 1-D: there is no sideways direction.
  const Obstacle line = point_obstacle(VectorXd::Zero(1), FieldType::kSteering);
  ASSERT_NEAR(coupling(line, VectorXd::Constant(1, -1.0), VectorXd::Constant(1, 1.0)).norm(), 0.0,
              0.0);
}

void steering_head_on_pushes_sideways(void**) {
  // 2-D: moving along +x straight at the obstacle: pushed toward +y, (-v_y, v_x).
  Obstacle o = point_obstacle(VectorXd::Zero(2), FieldType::kSteering);
  o.radius = 0.3;
  const VectorXd C =
      coupling(o, (VectorXd(2) << -1.0, 0.0).finished(), (VectorXd(2) << 2.0, 0.0).finished());
  const double expected = steering_magnitude(o, 2.0, 0.0, 0.7);
  ASSERT_NEAR(C[0], 0.0, 0.0);
  ASSERT_NEAR(C[1], expected, 1e-9 * expected);
  assert_true(expected > 1.0);
  // 3-D and 6-D: normal to v, the deterministic head_on_escape direction.
  for (int dimension : {3, 6}) {
    Obstacle o3 = point_obstacle(VectorXd::Zero(dimension), FieldType::kSteering);
    VectorXd v = VectorXd::Zero(dimension);
    v[0] = 0.3;
    v[dimension - 1] = -0.4;
    const VectorXd x = -2.0 * v;
    const VectorXd C3 = coupling(o3, x, v);
    const FieldVector e = dmpfield::head_on_escape(v);
    ASSERT_NEAR(e.norm(), 1.0, 1e-12);
    ASSERT_NEAR(e.dot(v), 0.0, 1e-12);
    ASSERT_NEAR((C3 - steering_magnitude(o3, 0.5, 0.0, x.norm()) * VectorXd(e)).norm(), 0.0,
                1e-9 * C3.norm());
  }
}

Obstacle volumetric_obstacle(std::mt19937& rng, int dimension) {
  Obstacle o = point_obstacle(random_vector(rng, dimension, 0.5), FieldType::kVolumetric);
  o.radius = uniform(rng, 0.05, 0.6);
  if (uniform(rng, 0.0, 1.0) < 0.7) {
    o.semi_axes = FieldVector(dimension);
    for (int i = 0; i < dimension; ++i) o.semi_axes[i] = uniform(rng, 0.05, 0.8);
  }
  if (uniform(rng, 0.0, 1.0) < 0.5) o.velocity = random_vector(rng, dimension, 0.8);
  const double betas[] = {1.0, 2.0, 2.5};
  o.volumetric_beta = betas[std::uniform_int_distribution<int>(0, 2)(rng)];
  o.volumetric_lambda = uniform(rng, 0.0, 10.0);
  o.volumetric_eta = uniform(rng, 0.5, 3.0);
  o.volumetric_gain = uniform(rng, 0.0, 1.0) < 0.5 ? 0.0 : uniform(rng, 0.1, 10.0);
  o.volumetric_decay = uniform(rng, 0.0, 3.0);
  o.validate();
  return o;
}

void volumetric_gradient_matches_finite_differences(void**) {
  constexpr int kWanted = 200;
  std::mt19937 rng(2019u);
  for (int dimension : {1, 2, 3, 6}) {
    int checked = 0;
    for (int attempt = 0; attempt < 400000 && checked < kWanted; ++attempt) {
      const Obstacle o = volumetric_obstacle(rng, dimension);
      const VectorXd x = random_vector(rng, dimension, 2.0);
      const VectorXd v = random_vector(rng, dimension, 1.5);
      const double K = dmpfield::volumetric_isopotential(o, x);
      if (K < 0.05) continue;  // near or inside the surface: saturated
      // Away from the kink cos theta = 0 (theta from grad K).
      const VectorXd inv =
          (o.semi_axes.size() ? VectorXd(o.semi_axes) : VectorXd::Constant(dimension, o.radius))
              .cwiseInverse();
      const VectorXd g = 2.0 * inv.cwiseProduct(inv).cwiseProduct(x - o.position);
      const VectorXd rel = v - o.velocity;
      const double c = g.dot(rel) / (g.norm() * rel.norm());
      if (std::abs(c) < 1e-3) continue;
      const VectorXd C = coupling(o, x, v);
      if (C.norm() < 1e-9) continue;
      const double h = 1e-6 * std::max(1.0, x.norm());
      const VectorXd expected = numeric_coupling(o, x, v, h);
      ASSERT_NEAR((C - expected).norm() / C.norm(), 0.0, 1e-5);
      ++checked;
    }
    ASSERT_NEAR(checked, kWanted, 0);
  }
}

void volumetric_surface_is_the_ellipsoid(void**) {
  Obstacle o = point_obstacle((VectorXd(3) << 1.0, 2.0, 3.0).finished(), FieldType::kVolumetric);
  o.semi_axes = (FieldVector(3) << 0.5, 0.2, 0.1).finished();
  o.validate();
  std::mt19937 rng(11u);
  for (int i = 0; i < 200; ++i) {
    VectorXd u = random_vector(rng, 3, 1.0);
    u /= u.norm();
    // The surface point along u: t with |A^-1 t u| = 1.
    const double t = 1.0 / u.cwiseQuotient(VectorXd(o.semi_axes)).norm();
    const VectorXd on = o.position + t * u;
    ASSERT_NEAR(dmpfield::volumetric_isopotential(o, on), 0.0, 1e-12);
    ASSERT_NEAR(dmpfield::surface_distance(o, on), 0.0, 1e-12);
    assert_true(dmpfield::surface_distance(o, o.position + 0.5 * t * u) < 0.0);
    const VectorXd out = o.position + 2.0 * t * u;
    ASSERT_NEAR(dmpfield::surface_distance(o, out), t, 1e-12);
  }
  ASSERT_NEAR(dmpfield::surface_distance(o, o.position), -0.1, 0.0);
}

void volumetric_is_finite_and_outward_near_and_inside(void**) {
  std::mt19937 rng(21u);
  for (int trial = 0; trial < 2000; ++trial) {
    const int dimension = 1 + trial % 6;
    Obstacle o = volumetric_obstacle(rng, dimension);
    o.volumetric_gain = 1.0;
    const double scale = trial % 3 == 0 ? 1e-300 : uniform(rng, 0.0, 0.3);
    const VectorXd x = o.position + scale * random_vector(rng, dimension, 1.0);
    const VectorXd v = random_vector(rng, dimension, 1.0);
    const VectorXd C = coupling(o, x, v);
    assert_true(C.allFinite());
    assert_true(std::isfinite(dmpfield::potential(o, x, v)));
  }
  // A still point inside the ellipsoid with the static part: pushed outward.
  Obstacle o = point_obstacle(VectorXd::Zero(2), FieldType::kVolumetric);
  o.radius = 0.3;
  o.volumetric_gain = 1.0;
  const VectorXd C = coupling(o, (VectorXd(2) << 0.1, 0.05).finished(), VectorXd::Zero(2));
  assert_true(C[0] > 0.0 && C[1] > 0.0);
  ASSERT_NEAR(coupling(o, VectorXd::Zero(2), VectorXd::Unit(2, 0)).norm(), 0.0, 0.0);
}

void validate_rejects_bad_new_parameters(void**) {
  const auto rejected = [](const Obstacle& o, const std::string& member) {
    try {
      o.validate();
    } catch (const std::invalid_argument& e) {
      assert_true(std::string(e.what()).find(member) != std::string::npos);
      assert_false(o.is_valid());
      return;
    }
    fail_msg("accepted an invalid %s", member.c_str());
  };
  Obstacle o = point_obstacle(VectorXd::Zero(2), FieldType::kSteering);
  o.validate();
  Obstacle bad = o;
  bad.gamma = -1.0;
  rejected(bad, "Obstacle.gamma");
  bad = o;
  bad.steering_beta = NAN;
  rejected(bad, "Obstacle.steering_beta");
  bad = o;
  bad.semi_axes = FieldVector::Constant(2, 0.3);  // not volumetric
  rejected(bad, "semi_axes");
  Obstacle v = point_obstacle(VectorXd::Zero(2), FieldType::kVolumetric);
  v.validate();  // a point: the sphere of min_distance
  v.semi_axes = FieldVector::Constant(3, 0.3);
  rejected(v, "Obstacle.semi_axes has 3 entries");
  v.semi_axes = (FieldVector(2) << 0.3, 0.0).finished();
  rejected(v, "Obstacle.semi_axes[1]");
  v.semi_axes = FieldVector::Constant(2, 0.3);
  v.validate();
  bad = v;
  bad.volumetric_beta = 0.5;
  rejected(bad, "Obstacle.volumetric_beta");
  bad = v;
  bad.volumetric_eta = 0.0;
  rejected(bad, "Obstacle.volumetric_eta");
}

// The 2-D min_accel demonstration of issue 17 from [-3, 0] (or `start`) to [3, 0] (T = 5 s,
// alpha_z 50), rolled out for 2 tau with the obstacles, the outcome's detector at the rollout's
// defaults.
dmpfield::OutcomeReport roll_out(const Obstacle* obstacles, int count, const VectorXd& start,
                                 double* min_clearance = nullptr, bool with_goal = false) {
  dmpfield::DmpParameters parameters;
  parameters.alpha_z = 50.0;
  parameters.alpha_x = 1.0;
  parameters.n_basis = 100;
  const VectorXd goal = (VectorXd(2) << 3.0, 0.0).finished();
  const dmpfield::Trajectory demo =
      dmpfield::min_accel_trajectory(start, goal, VectorXd::Zero(2), VectorXd::Zero(2), 5.0, 0.001);
  const dmpfield::DiscreteDmp dmp(parameters, demo);
  dmpfield::DiscreteDmpRollout rollout(dmp);
  dmpfield::ProgressSettings settings;
  settings.stall_speed = 0.02 * 6.0 / 5.0;
  settings.stall_time = 0.5;
  settings.goal_tolerance = 0.06;
  dmpfield::ProgressMonitor monitor(settings, 2);
  VectorXd C = VectorXd::Zero(2);
  double clearance = 1e9;
  for (int k = 0; k <= 10000; ++k) {
    const VectorXd& y = rollout.position();
    monitor.update(k * 0.001, y, rollout.goal(), obstacles, count);
    clearance = std::min(clearance, dmpfield::min_surface_distance(obstacles, count, y));
    if (with_goal) {
      dmpfield::obstacle_coupling(obstacles, count, y, rollout.velocity(), C, rollout.goal());
    } else {
      dmpfield::obstacle_coupling(obstacles, count, y, rollout.velocity(), C);
    }
    assert_true(rollout.step(0.001, C) == dmpfield::Status::kOk);
  }
  if (min_clearance != nullptr) *min_clearance = clearance;
  return monitor.report();
}

dmpfield::OutcomeReport roll_out(const Obstacle& obstacle, double* min_clearance = nullptr) {
  return roll_out(&obstacle, 1, (VectorXd(2) << -3.0, 0.0).finished(), min_clearance);
}

void steering_rollout_goes_past_a_point_obstacle_head_on(void**) {
  Obstacle o = point_obstacle(VectorXd::Zero(2), FieldType::kSteering);
  double clearance = 0.0;
  const dmpfield::OutcomeReport r = roll_out(o, &clearance);
  ASSERT_NEAR(static_cast<double>(r.outcome), static_cast<double>(dmpfield::Outcome::kReached), 0);
  assert_true(r.goal_distance < 0.06);
  assert_true(clearance > 0.01);  // it went around, not through
}

void dynamic_head_on_is_reported_stalled(void**) {
  Obstacle o = point_obstacle(VectorXd::Zero(2), FieldType::kDynamic);
  o.radius = 0.3;
  const dmpfield::OutcomeReport r = roll_out(o);
  ASSERT_NEAR(static_cast<double>(r.outcome), static_cast<double>(dmpfield::Outcome::kStalled), 0);
  assert_false(r.goal_blocked);
  assert_true(r.goal_distance > 3.0);  // stuck in front of the sphere, as issue 17 measured
  ASSERT_NEAR(r.obstacle, 0, 0);
  assert_true(r.clearance >= 0.0 && r.clearance < 0.1);
  assert_true(r.time < 10.0);
}

void goal_inside_an_obstacle_is_reported_at_once(void**) {
  Obstacle o = point_obstacle((VectorXd(2) << 3.0, 0.0).finished(), FieldType::kDynamic);
  o.radius = 0.3;
  const dmpfield::OutcomeReport r = roll_out(o);
  ASSERT_NEAR(static_cast<double>(r.outcome), static_cast<double>(dmpfield::Outcome::kStalled), 0);
  assert_true(r.goal_blocked);
  ASSERT_NEAR(r.time, 0.0, 0.0);
  ASSERT_NEAR(r.clearance, -0.3, 1e-12);
}

void free_run_is_reached(void**) {
  Obstacle o = point_obstacle((VectorXd(2) << 0.0, 5.0).finished(), FieldType::kDynamic);
  o.radius = 0.3;
  const dmpfield::OutcomeReport r = roll_out(o);
  ASSERT_NEAR(static_cast<double>(r.outcome), static_cast<double>(dmpfield::Outcome::kReached), 0);
  ASSERT_NEAR(r.time, 10.0, 1e-9);
}

void collision_is_reported(void**) {
  // No field acts (lambda 0): the motion goes through the sphere.
  Obstacle o = point_obstacle(VectorXd::Zero(2), FieldType::kDynamic);
  o.radius = 0.3;
  o.lambda = 0.0;
  const dmpfield::OutcomeReport r = roll_out(o);
  ASSERT_NEAR(static_cast<double>(r.outcome), static_cast<double>(dmpfield::Outcome::kCollided), 0);
  assert_true(r.clearance < 0.0 && r.clearance > -0.01);  // the first step inside
}

// The modulation's claim: around a convex (spherical) obstacle met exactly head on, the goal is
// reached and the sphere never entered.
void modulation_head_on_reaches_the_goal(void**) {
  Obstacle o = point_obstacle(VectorXd::Zero(2), FieldType::kModulation);
  o.radius = 0.3;
  o.modulation_tau = 5.0;
  double clearance = 0.0;
  const dmpfield::OutcomeReport r = roll_out(o, &clearance);
  ASSERT_NEAR(static_cast<double>(r.outcome), static_cast<double>(dmpfield::Outcome::kReached), 0);
  assert_true(clearance > 0.0);
  // And it is zero when moving away, finite at the centre.
  const VectorXd away = coupling(o, (VectorXd(2) << 1.0, 0.0).finished(), VectorXd::Unit(2, 0));
  ASSERT_NEAR(away.norm(), 0.0, 0.0);
  assert_true(coupling(o, VectorXd::Zero(2), VectorXd::Unit(2, 0)).allFinite());
  // Head on, on the surface (Gamma 1: the cone is the half space): v_m has the speed |v| along
  // the escape of n, (0, -1), and, within the margin, the push speed outward along n = (-1, 0).
  const VectorXd x = (VectorXd(2) << -0.3, 0.0).finished();
  const VectorXd v = (VectorXd(2) << 1.0, 0.0).finished();
  const VectorXd C = coupling(o, x, v);
  const double push =
      dmpfield::kModulationPush / o.modulation_tau * dmpfield::kModulationMargin * o.radius;
  const VectorXd v_m = (VectorXd(2) << -push, -1.0).finished();
  ASSERT_NEAR((C - o.modulation_gain * o.modulation_tau * (v_m - v)).norm(), 0.0, 1e-9 * C.norm());
}

Obstacle modulation_sphere(std::mt19937& rng, int dimension) {
  Obstacle o = point_obstacle(random_vector(rng, dimension, 0.5), FieldType::kModulation);
  o.radius = uniform(rng, 0.05, 0.6);
  if (uniform(rng, 0.0, 1.0) < 0.5) o.velocity = random_vector(rng, dimension, 0.8);
  o.modulation_tau = uniform(rng, 0.5, 5.0);
  o.modulation_reach = uniform(rng, 1.2, 8.0);
  o.validate();
  return o;
}

// The union of two (or three) coincident spheres is the sphere: the field is the one sphere's.
void modulation_of_coincident_spheres_is_one_sphere(void**) {
  std::mt19937 rng(2012u);
  int acting = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const int dimension = 2 + trial % 5;
    const Obstacle o = modulation_sphere(rng, dimension);
    const VectorXd x = o.position + random_vector(rng, dimension, 2.0 * o.radius);
    const VectorXd v = random_vector(rng, dimension, 3.0);
    const Obstacle same[3] = {o, o, o};
    VectorXd one = VectorXd::Zero(dimension), two = one, three = one;
    dmpfield::obstacle_coupling(&o, 1, x, v, one);
    dmpfield::obstacle_coupling(same, 2, x, v, two);
    dmpfield::obstacle_coupling(same, 3, x, v, three);
    assert_true(one.allFinite());
    ASSERT_NEAR((two - one).norm(), 0.0, 1e-12 * (1.0 + one.norm()));
    ASSERT_NEAR((three - one).norm(), 0.0, 1e-12 * (1.0 + one.norm()));
    if (one.norm() > 0.0) ++acting;
  }
  assert_true(acting > 500);  // the comparison was not only of zeros
}

// Along straight lines through the sphere's neighbourhood (in, across the reach, the cone's edge
// and the margin, to the surface) C changes between close points by no more than a Lipschitz
// bound: no jump, and C = 0 beyond the reach. The one discontinuity is across the head-on axis
// (x - o parallel to v_rel), where the side of the turn flips, as the steering field's does;
// lines that come near it are left out.
void modulation_is_continuous_and_ends_at_its_reach(void**) {
  std::mt19937 rng(2019u);
  int checked = 0;
  for (int trial = 0; trial < 2000 && checked < 200; ++trial) {
    const int dimension = 2 + trial % 3;
    const Obstacle o = modulation_sphere(rng, dimension);
    const VectorXd v = random_vector(rng, dimension, 3.0);
    const VectorXd rel = v - o.velocity;
    const double reach = o.modulation_reach * o.radius;
    const VectorXd a = random_vector(rng, dimension, 1.0).normalized();
    VectorXd b = random_vector(rng, dimension, 1.0).normalized();
    if (a.dot(b) < 0.0) b = -b;
    const VectorXd far = o.position + 1.5 * reach * a;
    const VectorXd near = o.position + 1.001 * o.radius * b;
    const int steps = 20000;
    bool away_from_axis = true;
    for (int i = 0; i <= steps && away_from_axis; ++i) {
      const VectorXd d = far + (near - far) * (static_cast<double>(i) / steps) - o.position;
      const double sine =
          std::sqrt(std::max(0.0, 1.0 - std::pow(d.dot(rel) / (d.norm() * rel.norm()), 2)));
      away_from_axis = sine > 0.1 && d.norm() > 0.5 * o.radius;
    }
    if (!away_from_axis) continue;
    VectorXd previous = coupling(o, far, v);
    ASSERT_NEAR(previous.norm(), 0.0, 0.0);
    const double k = o.modulation_gain * o.modulation_tau;
    const double push = dmpfield::kModulationPush / o.modulation_tau;
    const double step = (near - far).norm() / steps;
    const double bound = 4.0 * k * (10.0 * rel.norm() / o.radius + push) * step;
    for (int i = 1; i <= steps; ++i) {
      const VectorXd x = far + (near - far) * (static_cast<double>(i) / steps);
      const VectorXd C = coupling(o, x, v);
      assert_true(C.allFinite());
      if ((x - o.position).norm() >= reach) ASSERT_NEAR(C.norm(), 0.0, 0.0);
      if (!((C - previous).norm() <= bound)) {
        fail_msg("jump %g, bound %g, at |x - o| / r = %g (reach %g)", (C - previous).norm(), bound,
                 (x - o.position).norm() / o.radius, o.modulation_reach);
      }
      previous = C;
    }
    ++checked;
  }
  ASSERT_NEAR(checked, 200, 0);
}

// No entry from any start of a grid around the head-on line, and the goal reached from each.
void modulation_never_enters_from_a_grid_of_starts(void**) {
  Obstacle o = point_obstacle(VectorXd::Zero(2), FieldType::kModulation);
  o.radius = 0.3;
  o.modulation_tau = 5.0;
  for (double sx : {-3.0, -2.0, -1.0}) {
    for (double sy = -0.6; sy <= 0.6001; sy += 0.15) {
      const VectorXd start = (VectorXd(2) << sx, sy).finished();
      double clearance = 0.0;
      const dmpfield::OutcomeReport r = roll_out(&o, 1, start, &clearance);
      assert_true(clearance > 0.0);
      ASSERT_NEAR(static_cast<double>(r.outcome), static_cast<double>(dmpfield::Outcome::kReached),
                  0);
    }
  }
}

// Two spheres overlapping across the path (a union that is not a sphere), met head on: the sum
// of per-sphere turns used to steer into the neighbour; the union is passed without entry.
void modulation_passes_two_overlapping_spheres(void**) {
  Obstacle pair[2] = {point_obstacle((VectorXd(2) << 0.0, -0.2).finished(), FieldType::kModulation),
                      point_obstacle((VectorXd(2) << 0.0, 0.2).finished(), FieldType::kModulation)};
  for (Obstacle& o : pair) {
    o.radius = 0.3;
    o.modulation_tau = 5.0;
  }
  double clearance = 0.0;
  const dmpfield::OutcomeReport r =
      roll_out(pair, 2, (VectorXd(2) << -3.0, 0.0).finished(), &clearance);
  assert_true(clearance > 0.0);
  ASSERT_NEAR(static_cast<double>(r.outcome), static_cast<double>(dmpfield::Outcome::kReached), 0);
}

// A U of touching spheres (a half circle of radius w round c on the goal's side, arms toward
// the start), spheres of radius r every 1.5 r.
std::vector<Obstacle> pocket(const VectorXd& c, double w, double r, double arm) {
  std::vector<Obstacle> spheres;
  const auto add = [&](double px, double py) {
    Obstacle o = point_obstacle((VectorXd(2) << px, py).finished(), FieldType::kModulation);
    o.radius = r;
    o.modulation_tau = 5.0;
    spheres.push_back(o);
  };
  const double pi = 3.14159265358979323846;
  const int bottom = static_cast<int>(std::ceil(pi * w / (1.5 * r)));
  for (int i = 0; i <= bottom; ++i) {
    const double phi = -0.5 * pi + pi * i / bottom;
    add(c[0] + w * std::cos(phi), c[1] + w * std::sin(phi));
  }
  const int arms = static_cast<int>(std::ceil(arm / (1.5 * r)));
  for (int i = 1; i <= arms; ++i) {
    for (double side : {-1.0, 1.0}) add(c[0] - arm * i / arms, c[1] + side * w);
  }
  return spheres;
}

// The modulation's claim for a pocket: given the goal, the cluster of touching spheres is one
// body, its enclosing sphere, and the DMP goes round the pocket to the goal without entering a
// sphere; without the goal (every sphere alone) it does not get out of the pocket.
void modulation_leaves_a_pocket_given_its_goal(void**) {
  for (double arm : {0.0, 0.4, 0.8}) {
    const std::vector<Obstacle> u = pocket((VectorXd(2) << 0.0, 0.1).finished(), 0.8, 0.2, arm);
    const int n = static_cast<int>(u.size());
    double clearance = 0.0;
    const VectorXd start = (VectorXd(2) << -3.0, 0.0).finished();
    const dmpfield::OutcomeReport held = roll_out(u.data(), n, start, &clearance, false);
    assert_true(held.outcome != dmpfield::Outcome::kReached);
    const dmpfield::OutcomeReport out = roll_out(u.data(), n, start, &clearance, true);
    ASSERT_NEAR(static_cast<double>(out.outcome), static_cast<double>(dmpfield::Outcome::kReached),
                0);
    assert_true(clearance > 0.0);
    // The clusters allocate nothing.
    VectorXd C = VectorXd::Zero(2);
    const VectorXd x = (VectorXd(2) << -2.0, 0.3).finished(), v = VectorXd::Unit(2, 0);
    const VectorXd goal = (VectorXd(2) << 3.0, 0.0).finished();
    const std::size_t before = dmpfield::test::g_allocations;
    dmpfield::obstacle_coupling(u.data(), n, x, v, C, goal);
    ASSERT_NEAR(static_cast<double>(dmpfield::test::g_allocations - before), 0.0, 0.0);
    assert_true(C.norm() > 0.0);
  }
}

// The goal changes nothing where no still spheres touch (every body alone), nor where the goal
// lies in a cluster's enclosing sphere (its spheres then act alone): the same C to the bit.
void modulation_goal_acts_only_through_clusters(void**) {
  std::mt19937 rng(29u);
  int clusters_left_alone = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int dimension = 2 + trial % 2;
    std::vector<Obstacle> set;
    for (int i = 0; i < 4; ++i) {
      Obstacle o = modulation_sphere(rng, dimension);
      o.position *= 6.0;  // far apart: mostly not touching
      set.push_back(o);
    }
    const VectorXd x = random_vector(rng, dimension, 3.0);
    const VectorXd v = random_vector(rng, dimension, 2.0);
    VectorXd goal = random_vector(rng, dimension, 3.0);
    bool touching = false;
    for (int a = 0; a < 4; ++a) {
      for (int b = a + 1; b < 4; ++b) {
        touching |= set[a].velocity.squaredNorm() == 0.0 && set[b].velocity.squaredNorm() == 0.0 &&
                    (set[a].position - set[b].position).norm() <= set[a].radius + set[b].radius;
      }
    }
    if (trial % 4 == 0) {  // two touching still spheres, the goal between them
      set[1] = set[0];
      set[1].velocity.setZero();
      set[0].velocity.setZero();
      set[1].position += VectorXd::Unit(dimension, 0) * 1.5 * set[0].radius;
      goal = set[0].position + VectorXd::Unit(dimension, 1) * 1.05 * set[0].radius;
      ++clusters_left_alone;
      touching = false;
    }
    if (touching) continue;
    VectorXd without = VectorXd::Zero(dimension), with = without;
    dmpfield::obstacle_coupling(set.data(), 4, x, v, without);
    dmpfield::obstacle_coupling(set.data(), 4, x, v, with, goal);
    ASSERT_NEAR((with - without).norm(), 0.0, 0.0);
  }
  assert_true(clusters_left_alone == 100);
}

// add_modulation takes the modulation obstacles only, and of them the moving or the still ones
// (the planner after tau): each group's result is the union of that group alone.
void add_modulation_takes_its_group(void**) {
  std::mt19937 rng(17u);
  int acting = 0;
  for (int trial = 0; trial < 500; ++trial) {
    Obstacle still = modulation_sphere(rng, 2);
    still.velocity.setZero();
    Obstacle moving = modulation_sphere(rng, 2);
    moving.velocity = random_vector(rng, 2, 0.8);
    Obstacle other = still;
    other.field = FieldType::kDynamic;
    const Obstacle all[3] = {still, moving, other};
    const VectorXd x = still.position + random_vector(rng, 2, 2.0 * still.radius);
    const VectorXd v = random_vector(rng, 2, 3.0);
    VectorXd expected_still = VectorXd::Zero(2), expected_moving = expected_still;
    dmpfield::obstacle_coupling(&still, 1, x, v, expected_still);
    dmpfield::obstacle_coupling(&moving, 1, x, v, expected_moving);
    VectorXd got_still = VectorXd::Zero(2), got_moving = got_still, got_all = got_still;
    dmpfield::add_modulation(all, 3, x, v, got_still, dmpfield::ObstacleMotion::kStill);
    dmpfield::add_modulation(all, 3, x, v, got_moving, dmpfield::ObstacleMotion::kMoving);
    dmpfield::add_modulation(all, 3, x, v, got_all);
    ASSERT_NEAR((got_still - expected_still).norm(), 0.0, 1e-12 * (1.0 + expected_still.norm()));
    ASSERT_NEAR((got_moving - expected_moving).norm(), 0.0, 1e-12 * (1.0 + expected_moving.norm()));
    VectorXd union_of_two = VectorXd::Zero(2);
    dmpfield::obstacle_coupling(all, 2, x, v, union_of_two);
    ASSERT_NEAR((got_all - union_of_two).norm(), 0.0, 1e-12 * (1.0 + union_of_two.norm()));
    if (expected_still.norm() > 0.0) ++acting;
  }
  assert_true(acting > 50);
}

// The planner's clearance_radius inflates an ellipsoid along each axis, as it does a radius.
void obstacle_set_inflates_semi_axes(void**) {
  dmpfield::ObstacleSet set(3, 0.05);
  Obstacle o = point_obstacle((VectorXd(3) << 0.5, 0.0, 0.3).finished(), FieldType::kVolumetric);
  o.semi_axes = (FieldVector(3) << 0.1, 0.2, 0.3).finished();
  set.add_permanent(o);
  set.gather(0.0);
  ASSERT_NEAR(set.gathered(), 1, 0);
  const Obstacle& field = set.field_obstacles()[0];
  ASSERT_NEAR((VectorXd(field.semi_axes) - (VectorXd(3) << 0.15, 0.25, 0.35).finished()).norm(),
              0.0, 1e-15);
  ASSERT_NEAR((VectorXd(set.obstacles()[0].semi_axes) - VectorXd(o.semi_axes)).norm(), 0.0, 0.0);
}

void new_fields_and_the_monitor_allocate_nothing(void**) {
  std::mt19937 rng(3u);
  Obstacle obstacles[4] = {steering_obstacle(rng, 3), volumetric_obstacle(rng, 3),
                           volumetric_obstacle(rng, 3),
                           point_obstacle(VectorXd::Zero(3), FieldType::kModulation)};
  obstacles[3].radius = 0.1;
  obstacles[2].volumetric_gain = 2.0;
  obstacles[2].semi_axes = FieldVector::Constant(3, 0.2);
  const VectorXd x = (VectorXd(3) << 0.1, 0.2, 0.3).finished();
  const VectorXd v = (VectorXd(3) << -0.4, 0.1, -0.2).finished();
  const VectorXd goal = VectorXd::Zero(3);
  VectorXd C = VectorXd::Zero(3);
  dmpfield::ProgressSettings settings;
  dmpfield::ProgressMonitor monitor(settings, 3);
  double sink = 0.0;
  const std::size_t before = dmpfield::test::g_allocations;
  for (int k = 0; k < 100; ++k) {
    dmpfield::obstacle_coupling(obstacles, 4, x, v, C);
    dmpfield::obstacle_coupling(obstacles, 4, x, v, C, goal);
    for (const Obstacle& o : obstacles) sink += dmpfield::potential(o, x, v);
    sink += dmpfield::surface_distance(obstacles[2], x) + dmpfield::head_on_escape(v)[0];
    monitor.update(0.01 * k, x, goal, obstacles, 3);
  }
  const std::size_t allocations = dmpfield::test::g_allocations - before;
  assert_true(std::isfinite(sink) && C.allFinite());
  ASSERT_NEAR(static_cast<double>(allocations), 0.0, 0.0);
}

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(steering_is_zero_when_moving_away),
                   cmocka_unit_test(steering_is_normal_to_the_relative_velocity_and_points_away),
                   cmocka_unit_test(steering_magnitude_rises_to_one_over_beta_then_falls),
                   cmocka_unit_test(steering_is_finite_everywhere),
                   cmocka_unit_test(steering_head_on_pushes_sideways),
                   cmocka_unit_test(volumetric_gradient_matches_finite_differences),
                   cmocka_unit_test(volumetric_surface_is_the_ellipsoid),
                   cmocka_unit_test(volumetric_is_finite_and_outward_near_and_inside),
                   cmocka_unit_test(validate_rejects_bad_new_parameters),
                   cmocka_unit_test(steering_rollout_goes_past_a_point_obstacle_head_on),
                   cmocka_unit_test(dynamic_head_on_is_reported_stalled),
                   cmocka_unit_test(goal_inside_an_obstacle_is_reported_at_once),
                   cmocka_unit_test(free_run_is_reached), cmocka_unit_test(collision_is_reported),
                   cmocka_unit_test(new_fields_and_the_monitor_allocate_nothing),
                   cmocka_unit_test(modulation_head_on_reaches_the_goal),
                   cmocka_unit_test(modulation_of_coincident_spheres_is_one_sphere),
                   cmocka_unit_test(modulation_is_continuous_and_ends_at_its_reach),
                   cmocka_unit_test(modulation_never_enters_from_a_grid_of_starts),
                   cmocka_unit_test(modulation_passes_two_overlapping_spheres),
                   cmocka_unit_test(modulation_leaves_a_pocket_given_its_goal),
                   cmocka_unit_test(modulation_goal_acts_only_through_clusters),
                   cmocka_unit_test(add_modulation_takes_its_group),
                   cmocka_unit_test(obstacle_set_inflates_semi_axes))
