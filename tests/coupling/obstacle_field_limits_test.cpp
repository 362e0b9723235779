// SPDX-License-Identifier: BSD-3-Clause
// Tests of the obstacle fields (report eqs. 3.1, 3.3-3.8) at their limits: zero and tiny speeds,
// finiteness at and near the centre and at theta = 90 degrees, saturation inside the sphere,
// where the static and dynamic fields vanish, and the relative velocity. Part of
// test_obstacle_field (its main(): obstacle_field_test.cpp).
#include <Eigen/Core>
#include <cmath>
#include <random>

#include "coupling/field_support.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::FieldType;
using dmpfield::FieldVector;
using dmpfield::Obstacle;
using dmpfield::test::assert_finite;
using dmpfield::test::assert_not_inward;
using dmpfield::test::coupling;
using dmpfield::test::coupling_bound;
using dmpfield::test::point_obstacle;
using dmpfield::test::random_obstacle;
using dmpfield::test::random_vector;
using dmpfield::test::uniform;
using Eigen::VectorXd;

void zero_speed_gives_zero_dynamic_field(void**) {
  const Obstacle o = point_obstacle(VectorXd::Zero(3), FieldType::kDynamic);
  const VectorXd x = (VectorXd(3) << 0.3, -0.2, 0.1).finished();
  const VectorXd C = coupling(o, x, VectorXd::Zero(3));
  ASSERT_NEAR(C.norm(), 0.0, 0.0);
  ASSERT_NEAR(dmpfield::potential(o, x, VectorXd::Zero(3)), 0.0, 0.0);
}

// C is |v_rel| times a function of the direction of v_rel: exact down to |v| = 1e-300, where
// squaring the speed would underflow to zero.
void tiny_speed_scales_linearly(void**) {
  Obstacle o = point_obstacle(VectorXd::Zero(2), FieldType::kDynamic);
  o.beta = 2.5;
  const VectorXd x = (VectorXd(2) << -0.4, 0.1).finished();
  const VectorXd direction = (VectorXd(2) << 0.8, 0.6).finished();
  const VectorXd unit_speed = coupling(o, x, direction);
  ASSERT_BELOW(1.0, unit_speed.norm());
  for (double speed : {1e-150, 1e-300}) {
    const VectorXd C = coupling(o, x, speed * direction);
    assert_finite(C);
    ASSERT_NEAR((C / speed - unit_speed).norm() / unit_speed.norm(), 0.0, 1e-12);
    ASSERT_NEAR(dmpfield::potential(o, x, speed * direction) / speed,
                dmpfield::potential(o, x, direction), 1e-12);
  }
}

void centre_and_near_centre_are_finite(void**) {
  const VectorXd centre = (VectorXd(3) << 0.2, -0.1, 0.4).finished();
  for (FieldType field : {FieldType::kStatic, FieldType::kDynamic}) {
    for (double radius : {0.0, 0.3}) {
      Obstacle o = point_obstacle(centre, field);
      o.radius = radius;
      const VectorXd v = (VectorXd(3) << -1.0, 0.5, 0.2).finished();
      const VectorXd at_centre = coupling(o, centre, v);
      ASSERT_NEAR(at_centre.norm(), 0.0, 0.0);
      assert_true(std::isfinite(dmpfield::potential(o, centre, v)));
      for (double offset : {1e-12, 1e-300}) {
        const VectorXd x = centre + offset * (VectorXd(3) << 0.6, 0.0, 0.8).finished();
        const VectorXd C = coupling(o, x, v);
        assert_finite(C);
        assert_not_inward(o, x, C);
        ASSERT_BELOW(C.norm(), coupling_bound(o, x, v) * (1.0 + 1e-12));
        assert_true(std::isfinite(dmpfield::potential(o, x, v)));
      }
    }
  }
}

// Moving straight at the obstacle (cos theta = -1) leaves only the radial term
// lambda |v| / p^2 n; moving straight away (cos theta = 1) gives zero.
void velocity_parallel_and_antiparallel(void**) {
  for (double beta : {1.0, 2.0, 2.5}) {
    Obstacle o = point_obstacle(VectorXd::Zero(3), FieldType::kDynamic);
    o.radius = 0.2;
    o.beta = beta;
    const VectorXd n = (VectorXd(3) << 2.0, -1.0, 2.0).finished() / 3.0;
    const VectorXd x = 0.7 * n;
    const double p = 0.7 - 0.2;
    const VectorXd toward = coupling(o, x, -1.5 * n);
    assert_finite(toward);
    ASSERT_NEAR((toward - o.lambda * 1.5 / (p * p) * n).norm(), 0.0, 1e-12);
    ASSERT_NEAR(dmpfield::potential(o, x, -1.5 * n), o.lambda * 1.5 / p, 1e-12);
    const VectorXd away = coupling(o, x, 1.5 * n);
    ASSERT_NEAR(away.norm(), 0.0, 0.0);
  }
}

// At theta -> 90 degrees the factor (-cos theta)^(beta-1) stays bounded for beta >= 1;
// for beta > 1 C -> 0 there.
void non_integer_and_unit_beta_are_finite(void**) {
  const VectorXd x = (VectorXd(2) << 0.5, 0.0).finished();
  for (double beta : {1.0, 2.5}) {
    Obstacle o = point_obstacle(VectorXd::Zero(2), FieldType::kDynamic);
    o.beta = beta;
    for (double along : {-1e-12, -1e-300, 0.0}) {
      const VectorXd v = (VectorXd(2) << along, 1.0).finished();
      const VectorXd C = coupling(o, x, v);
      assert_finite(C);
      ASSERT_BELOW(C.norm(), coupling_bound(o, x, v) * (1.0 + 1e-12));
      if (beta > 1.0) ASSERT_BELOW(C.norm(), 1e-9);
    }
  }
}

void inside_sphere_pushes_outward(void**) {
  std::mt19937 rng(7u);
  for (FieldType field : {FieldType::kStatic, FieldType::kDynamic}) {
    for (int sample = 0; sample < 200; ++sample) {
      const int dimension = 2 + sample % 2;
      Obstacle o = random_obstacle(rng, dimension, field);
      o.radius = uniform(rng, 0.2, 1.0);
      const VectorXd direction = random_vector(rng, dimension, 1.0).normalized();
      const VectorXd x = o.position + uniform(rng, 0.0, o.radius) * direction;
      const VectorXd v = random_vector(rng, dimension, 2.0);
      const VectorXd C = coupling(o, x, v);
      assert_finite(C);
      assert_not_inward(o, x, C);
      ASSERT_BELOW(C.norm(), coupling_bound(o, x, v) * (1.0 + 1e-12));
      ASSERT_BELOW(dmpfield::surface_distance(o, x), 0.0);
      if (field == FieldType::kStatic) {
        const double p = o.min_distance;
        const VectorXd expected = o.eta * (1.0 / p - 1.0 / o.influence) / (p * p) * direction;
        ASSERT_NEAR((C - expected).norm() / expected.norm(), 0.0, 1e-12);
      }
    }
  }
}

void static_field_vanishes_beyond_influence(void**) {
  Obstacle o = point_obstacle(VectorXd::Zero(2), FieldType::kStatic);
  o.radius = 0.25;
  o.influence = 0.5;
  o.eta = 2.0;
  const VectorXd n = VectorXd::Unit(2, 1);
  const VectorXd v = VectorXd::Zero(2);
  for (double beyond : {1e-9, 0.1, 10.0}) {
    const VectorXd x = (0.25 + 0.5 + beyond) * n;
    ASSERT_NEAR(coupling(o, x, v).norm(), 0.0, 0.0);
    ASSERT_NEAR(dmpfield::potential(o, x, v), 0.0, 0.0);
  }
  // Inside p0, C = eta (p0 - p) / (p0 p^3) ~ eta eps / p0^4 and U ~ eta eps^2 / (2 p0^4).
  const double eps = 1e-9;
  const VectorXd inner = (0.25 + 0.5 - eps) * n;
  const VectorXd C = coupling(o, inner, v);
  ASSERT_BELOW(0.0, C.dot(n));
  ASSERT_NEAR(C.norm(), 2.0 * eps / std::pow(0.5, 4), 1e-12);
  ASSERT_BELOW(dmpfield::potential(o, inner, v), 1e-15);
}

void dynamic_field_vanishes_moving_away(void**) {
  std::mt19937 rng(11u);
  int checked = 0;
  while (checked < 100) {
    const Obstacle o = random_obstacle(rng, 3, FieldType::kDynamic);
    const VectorXd x = random_vector(rng, 3, 2.0);
    const VectorXd v = random_vector(rng, 3, 1.5);
    if (!((v - o.velocity).dot(x - o.position) > 0.0)) continue;
    ASSERT_NEAR(coupling(o, x, v).norm(), 0.0, 0.0);
    ASSERT_NEAR(dmpfield::potential(o, x, v), 0.0, 0.0);
    ++checked;
  }
}

// Only v - v_o matters: a point moving with the obstacle feels nothing, and a point at rest
// near an obstacle moving at u feels what it would moving at -u near the obstacle at rest.
void moving_obstacle_uses_relative_velocity(void**) {
  const VectorXd u = (VectorXd(2) << -0.1, -0.1).finished();
  Obstacle moving = point_obstacle(VectorXd::Zero(2), FieldType::kDynamic);
  moving.velocity = u;
  const Obstacle at_rest = point_obstacle(VectorXd::Zero(2), FieldType::kDynamic);
  const VectorXd x = (VectorXd(2) << -0.3, -0.2).finished();
  ASSERT_NEAR(coupling(moving, x, u).norm(), 0.0, 0.0);
  ASSERT_NEAR(dmpfield::potential(moving, x, u), 0.0, 0.0);
  const VectorXd C = coupling(moving, x, VectorXd::Zero(2));
  ASSERT_BELOW(1e-3, C.norm());
  ASSERT_NEAR((C - coupling(at_rest, x, -u)).norm(), 0.0, 1e-14);

  moving.advance(2.0);
  ASSERT_NEAR(moving.position[0], -0.2, 1e-15);
  ASSERT_NEAR(moving.position[1], -0.2, 1e-15);
}

}  // namespace

DMPFIELD_TEST_CASES(field_limit_cases, cmocka_unit_test(zero_speed_gives_zero_dynamic_field),
                    cmocka_unit_test(tiny_speed_scales_linearly),
                    cmocka_unit_test(centre_and_near_centre_are_finite),
                    cmocka_unit_test(velocity_parallel_and_antiparallel),
                    cmocka_unit_test(non_integer_and_unit_beta_are_finite),
                    cmocka_unit_test(inside_sphere_pushes_outward),
                    cmocka_unit_test(static_field_vanishes_beyond_influence),
                    cmocka_unit_test(dynamic_field_vanishes_moving_away),
                    cmocka_unit_test(moving_obstacle_uses_relative_velocity))
