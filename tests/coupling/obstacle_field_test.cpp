// SPDX-License-Identifier: BSD-3-Clause
// Tests of the static (report eq. 3.1) and dynamic (eqs. 3.3-3.8) obstacle fields and their sum
// (eq. 3.9): the Park 2008 reference value, gradients against central finite differences of
// potential(), the sum over obstacles, signed distances, validation and no allocation (finiteness
// at every singular input, saturation and where the fields vanish:
// obstacle_field_limits_test.cpp).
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

#include "coupling/field_support.hpp"
#include "test_support.hpp"

#include "allocation_counter.hpp"

using dmpfield::test::g_allocations;
using dmpfield::test::g_escape;

namespace {

using dmpfield::FieldType;
using dmpfield::FieldVector;
using dmpfield::Obstacle;
using dmpfield::test::assert_finite;
using dmpfield::test::assert_not_inward;
using dmpfield::test::coupling;
using dmpfield::test::coupling_bound;
using dmpfield::test::numeric_coupling;
using dmpfield::test::point_obstacle;
using dmpfield::test::random_obstacle;
using dmpfield::test::random_vector;
using dmpfield::test::uniform;
using Eigen::VectorXd;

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

DMPFIELD_TEST_MAIN_WITH(field_limit_cases, cmocka_unit_test(park_reference_value),
                        cmocka_unit_test(dynamic_gradient_matches_finite_differences),
                        cmocka_unit_test(static_gradient_matches_finite_differences),
                        cmocka_unit_test(sum_over_obstacles_equals_sum_of_singles),
                        cmocka_unit_test(surface_distance_is_signed),
                        cmocka_unit_test(validate_rejects_bad_parameters),
                        cmocka_unit_test(add_coupling_allocates_nothing))
