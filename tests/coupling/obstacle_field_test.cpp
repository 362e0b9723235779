// Tests of the static (report eq. 3.1) and dynamic (eqs. 3.3-3.8) obstacle fields and their sum
// (eq. 3.9): the Park 2008 reference value, gradients against central finite differences of
// potential(), finiteness at every singular input, saturation, validation and no allocation.
#include "dmpfield/coupling/obstacle_field.hpp"

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_support.hpp"

#include "allocation_counter.hpp"

using dmpfield::test::g_allocations;
using dmpfield::test::g_escape;

namespace {

using dmpfield::FieldType;
using dmpfield::FieldVector;
using dmpfield::Obstacle;
using Eigen::VectorXd;

double uniform(std::mt19937& rng, double low, double high) {
  return std::uniform_real_distribution<double>(low, high)(rng);
}

VectorXd random_vector(std::mt19937& rng, int dimension, double half_width) {
  VectorXd a(dimension);
  for (int i = 0; i < dimension; ++i) a[i] = uniform(rng, -half_width, half_width);
  return a;
}

Obstacle point_obstacle(const VectorXd& position, FieldType field) {
  Obstacle o;
  o.position = position;
  o.velocity = FieldVector::Zero(position.size());
  o.field = field;
  return o;
}

Obstacle random_obstacle(std::mt19937& rng, int dimension, FieldType field) {
  Obstacle o = point_obstacle(random_vector(rng, dimension, 0.5), field);
  if (uniform(rng, 0.0, 1.0) < 0.5) o.radius = uniform(rng, 0.05, 0.6);
  if (uniform(rng, 0.0, 1.0) < 0.5) o.velocity = random_vector(rng, dimension, 0.8);
  const double betas[] = {1.0, 2.0, 2.5, 3.7};
  o.beta = betas[std::uniform_int_distribution<int>(0, 3)(rng)];
  o.lambda = uniform(rng, 0.5, 10.0);
  o.eta = uniform(rng, 0.1, 3.0);
  o.influence = uniform(rng, 0.5, 2.5);
  o.validate();
  return o;
}

VectorXd coupling(const Obstacle& o, const VectorXd& x, const VectorXd& v) {
  VectorXd C = VectorXd::Zero(x.size());
  dmpfield::add_coupling(o, x, v, C);
  return C;
}

// -grad_x U by central differences of potential().
VectorXd numeric_coupling(const Obstacle& o, const VectorXd& x, const VectorXd& v, double h) {
  VectorXd C(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    VectorXd plus = x, minus = x;
    plus[i] += h;
    minus[i] -= h;
    C[i] = -(dmpfield::potential(o, plus, v) - dmpfield::potential(o, minus, v)) / (2.0 * h);
  }
  return C;
}

// Samples points away from the saturated region and from the field's kinks (cos theta = 0 for
// the dynamic field, p = p0 for the static one) and compares C with finite differences until
// `wanted` points with a non-zero field have been checked in each dimension.
void check_gradient(FieldType field, unsigned seed) {
  constexpr double kStep = 1e-6;
  constexpr double kRelativeTolerance = 1e-6;
  constexpr int kWanted = 60;
  std::mt19937 rng(seed);
  for (int dimension : {1, 2, 3, 6}) {
    int checked = 0;
    for (int attempt = 0; attempt < 200000 && checked < kWanted; ++attempt) {
      const Obstacle o = random_obstacle(rng, dimension, field);
      const VectorXd x = random_vector(rng, dimension, 2.0);
      const VectorXd v = random_vector(rng, dimension, 1.5);
      const VectorXd d = x - o.position;
      const VectorXd v_rel = v - o.velocity;
      const double p = d.norm() - o.radius;
      if (p < o.min_distance + 1e-2) continue;
      if (field == FieldType::kStatic && (p > o.influence || o.influence - p < 1e-3)) continue;
      if (field == FieldType::kDynamic) {
        const double cos_theta = v_rel.dot(d) / (v_rel.norm() * d.norm());
        if (!(cos_theta < -1e-3)) continue;
      }
      const VectorXd C = coupling(o, x, v);
      const VectorXd expected = numeric_coupling(o, x, v, kStep);
      if (C.norm() < 1e-9) continue;
      ASSERT_NEAR((C - expected).norm() / C.norm(), 0.0, kRelativeTolerance);
      ++checked;
    }
    ASSERT_NEAR(checked, kWanted, 0);
  }
}

// The bound |C| <= lambda |v_rel| (beta / (p max(|d|, min_distance)) + 1 / p^2) of the dynamic
// field, or eta / p^3 for the static one, with the saturated p.
double coupling_bound(const Obstacle& o, const VectorXd& x, const VectorXd& v) {
  const double centre = (x - o.position).norm();
  const double p = std::max(centre - o.radius, o.min_distance);
  if (o.field == FieldType::kStatic) return o.eta / (p * p * p);
  const double speed = (v - o.velocity).norm();
  return o.lambda * speed * (o.beta / (p * std::max(centre, o.min_distance)) + 1.0 / (p * p));
}

void assert_finite(const VectorXd& C) {
  assert_true(C.allFinite());
  assert_true(std::isfinite(C.norm()));
}

// Outward along n = (x - o) / |x - o|, or zero: C . n >= 0 up to rounding.
void assert_not_inward(const Obstacle& o, const VectorXd& x, const VectorXd& C) {
  const VectorXd d = x - o.position;
  if (d.norm() == 0.0) {
    ASSERT_NEAR(C.norm(), 0.0, 0.0);
    return;
  }
  ASSERT_BELOW(-1e-12 * (1.0 + C.norm()), C.dot(d) / d.norm());
}

void park_reference_value(void**) {
  Obstacle o = point_obstacle(VectorXd::Zero(2), FieldType::kDynamic);
  o.lambda = 1.0;
  o.beta = 2.0;
  const VectorXd C = coupling(o, (VectorXd(2) << -1.0, 0.3).finished(), VectorXd::Unit(2, 0));
  ASSERT_NEAR(C[0], -0.66107, 1e-5);
  ASSERT_NEAR(C[1], 0.725565, 1e-5);
}

void dynamic_gradient_matches_finite_differences(void**) {
  check_gradient(FieldType::kDynamic, 20080512u);
}

void static_gradient_matches_finite_differences(void**) {
  check_gradient(FieldType::kStatic, 19860301u);
}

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

void sum_over_obstacles_equals_sum_of_singles(void**) {
  std::mt19937 rng(3u);
  std::vector<Obstacle> obstacles;
  for (int i = 0; i < 5; ++i) {
    obstacles.push_back(
        random_obstacle(rng, 3, i % 2 == 0 ? FieldType::kDynamic : FieldType::kStatic));
  }
  for (int sample = 0; sample < 50; ++sample) {
    const VectorXd x = random_vector(rng, 3, 1.5);
    const VectorXd v = random_vector(rng, 3, 1.5);
    VectorXd expected = VectorXd::Zero(3);
    double nearest = std::numeric_limits<double>::infinity();
    for (const Obstacle& o : obstacles) {
      expected += coupling(o, x, v);
      nearest = std::min(nearest, dmpfield::surface_distance(o, x));
    }
    VectorXd C = VectorXd::Constant(3, 123.0);
    dmpfield::obstacle_coupling(obstacles.data(), static_cast<int>(obstacles.size()), x, v, C);
    ASSERT_NEAR((C - expected).norm(), 0.0, 1e-12 * (1.0 + expected.norm()));
    ASSERT_NEAR(
        dmpfield::min_surface_distance(obstacles.data(), static_cast<int>(obstacles.size()), x),
        nearest, 0.0);
  }
  VectorXd C = VectorXd::Constant(3, 123.0);
  dmpfield::obstacle_coupling(nullptr, 0, VectorXd::Zero(3), VectorXd::Zero(3), C);
  ASSERT_NEAR(C.norm(), 0.0, 0.0);
  assert_true(std::isinf(dmpfield::min_surface_distance(nullptr, 0, VectorXd::Zero(3))));
}

void surface_distance_is_signed(void**) {
  Obstacle o = point_obstacle((VectorXd(2) << 1.0, 1.0).finished(), FieldType::kDynamic);
  o.radius = 0.5;
  ASSERT_NEAR(dmpfield::surface_distance(o, (VectorXd(2) << 4.0, 5.0).finished()), 4.5, 1e-15);
  ASSERT_NEAR(dmpfield::surface_distance(o, (VectorXd(2) << 1.0, 1.2).finished()), -0.3, 1e-15);
}

std::string rejection(const Obstacle& o) {
  try {
    o.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

// Fails unless validate() throws std::invalid_argument with a message containing both parts.
void expect_rejected(const Obstacle& o, const char* member, const char* value) {
  assert_false(o.is_valid());
  const std::string message = rejection(o);
  if (message.find(member) == std::string::npos || message.find(value) == std::string::npos) {
    std::fprintf(stderr, "validate(): \"%s\" should name \"%s\" and \"%s\"\n", message.c_str(),
                 member, value);
    fail();
  }
}

void validate_rejects_bad_parameters(void**) {
  const Obstacle good = point_obstacle(VectorXd::Zero(3), FieldType::kDynamic);
  assert_true(rejection(good) == "accepted");
  assert_true(good.is_valid());
  Obstacle o = good;
  o.beta = 0.5;
  expect_rejected(o, "Obstacle.beta", "0.5");
  o = good;
  o.lambda = -1.0;
  expect_rejected(o, "Obstacle.lambda", "-1");
  o = good;
  o.eta = -2.0;
  expect_rejected(o, "Obstacle.eta", "-2");
  o = good;
  o.influence = 0.0;
  expect_rejected(o, "Obstacle.influence", "= 0");
  o = good;
  o.influence = -0.5;
  expect_rejected(o, "Obstacle.influence", "-0.5");
  o = good;
  o.radius = -0.1;
  expect_rejected(o, "Obstacle.radius", "-0.1");
  o = good;
  o.min_distance = 0.0;
  expect_rejected(o, "Obstacle.min_distance", "= 0");
  o = good;
  o.position[1] = std::numeric_limits<double>::quiet_NaN();
  expect_rejected(o, "Obstacle.position[1]", "nan");
  o = good;
  o.velocity[2] = std::numeric_limits<double>::infinity();
  expect_rejected(o, "Obstacle.velocity[2]", "inf");
  o = good;
  o.velocity = FieldVector::Zero(2);
  expect_rejected(o, "Obstacle.velocity", "2 entries, expected 3");
  o = good;
  o.position = FieldVector();
  o.velocity = FieldVector();
  expect_rejected(o, "Obstacle.position", "0 entries, expected 1..6");
  expect_rejected(Obstacle{}, "Obstacle.position", "0 entries");
  o = good;
  o.field = static_cast<FieldType>(7);
  expect_rejected(o, "Obstacle.field", "7");
}

void add_coupling_allocates_nothing(void**) {
  const std::size_t before_probe = g_allocations;
  {
    const VectorXd probe = VectorXd::Zero(100);
    g_escape = probe.data();
    const int* boxed = new int(3);
    g_escape = boxed;
    delete boxed;
  }
  ASSERT_NEAR(static_cast<double>(g_allocations - before_probe), 2.0, 0.0);

  std::mt19937 rng(5u);
  Obstacle obstacles[2] = {random_obstacle(rng, 3, FieldType::kDynamic),
                           random_obstacle(rng, 3, FieldType::kStatic)};
  const VectorXd x = (VectorXd(3) << 0.1, 0.2, 0.3).finished();
  const VectorXd v = (VectorXd(3) << -0.4, 0.1, -0.2).finished();
  const FieldVector x_fixed = x;
  VectorXd C = VectorXd::Zero(3);
  FieldVector C_fixed = FieldVector::Zero(3);
  double sink = 0.0;

  const std::size_t before = g_allocations;
  for (const Obstacle& o : obstacles) {
    dmpfield::add_coupling(o, x, v, C);
    dmpfield::add_coupling(o, x_fixed, v, C_fixed);
    sink += dmpfield::potential(o, x, v) + dmpfield::surface_distance(o, x_fixed);
  }
  dmpfield::obstacle_coupling(obstacles, 2, x, v, C);
  sink += dmpfield::min_surface_distance(obstacles, 2, x);
  obstacles[0].advance(1e-3);
  const std::size_t allocations = g_allocations - before;

  assert_true(std::isfinite(sink) && C.allFinite() && C_fixed.allFinite());
  ASSERT_NEAR(static_cast<double>(allocations), 0.0, 0.0);
}

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(park_reference_value),
                   cmocka_unit_test(dynamic_gradient_matches_finite_differences),
                   cmocka_unit_test(static_gradient_matches_finite_differences),
                   cmocka_unit_test(zero_speed_gives_zero_dynamic_field),
                   cmocka_unit_test(tiny_speed_scales_linearly),
                   cmocka_unit_test(centre_and_near_centre_are_finite),
                   cmocka_unit_test(velocity_parallel_and_antiparallel),
                   cmocka_unit_test(non_integer_and_unit_beta_are_finite),
                   cmocka_unit_test(inside_sphere_pushes_outward),
                   cmocka_unit_test(static_field_vanishes_beyond_influence),
                   cmocka_unit_test(dynamic_field_vanishes_moving_away),
                   cmocka_unit_test(moving_obstacle_uses_relative_velocity),
                   cmocka_unit_test(sum_over_obstacles_equals_sum_of_singles),
                   cmocka_unit_test(surface_distance_is_signed),
                   cmocka_unit_test(validate_rejects_bad_parameters),
                   cmocka_unit_test(add_coupling_allocates_nothing))
