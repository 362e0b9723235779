// SPDX-License-Identifier: BSD-3-Clause
// The helpers of the obstacle field tests (field_support.hpp). Out of line: inlined into the
// test functions, GCC 12 reports a false -Warray-bounds inside Eigen for the 3-vectors they make.
#include "coupling/field_support.hpp"

#include <algorithm>
#include <cmath>

#include "test_support.hpp"

namespace dmpfield::test {

double uniform(std::mt19937& rng, double low, double high) {
  return std::uniform_real_distribution<double>(low, high)(rng);
}

Eigen::VectorXd random_vector(std::mt19937& rng, int dimension, double half_width) {
  Eigen::VectorXd a(dimension);
  for (int i = 0; i < dimension; ++i) a[i] = uniform(rng, -half_width, half_width);
  return a;
}

Obstacle point_obstacle(const Eigen::VectorXd& position, FieldType field) {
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

Eigen::VectorXd numeric_coupling(const Obstacle& o, const Eigen::VectorXd& x,
                                 const Eigen::VectorXd& v, double h) {
  Eigen::VectorXd C(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::VectorXd plus = x, minus = x;
    plus[i] += h;
    minus[i] -= h;
    C[i] = -(potential(o, plus, v) - potential(o, minus, v)) / (2.0 * h);
  }
  return C;
}

Eigen::VectorXd coupling(const Obstacle& o, const Eigen::VectorXd& x, const Eigen::VectorXd& v) {
  Eigen::VectorXd C = Eigen::VectorXd::Zero(x.size());
  dmpfield::add_coupling(o, x, v, C);
  return C;
}

double coupling_bound(const Obstacle& o, const Eigen::VectorXd& x, const Eigen::VectorXd& v) {
  const double centre = (x - o.position).norm();
  const double p = std::max(centre - o.radius, o.min_distance);
  if (o.field == FieldType::kStatic) return o.eta / (p * p * p);
  const double speed = (v - o.velocity).norm();
  return o.lambda * speed * (o.beta / (p * std::max(centre, o.min_distance)) + 1.0 / (p * p));
}

void assert_finite(const Eigen::VectorXd& C) {
  assert_true(C.allFinite());
  assert_true(std::isfinite(C.norm()));
}

void assert_not_inward(const Obstacle& o, const Eigen::VectorXd& x, const Eigen::VectorXd& C) {
  const Eigen::VectorXd d = x - o.position;
  if (d.norm() == 0.0) {
    ASSERT_NEAR(C.norm(), 0.0, 0.0);
    return;
  }
  ASSERT_BELOW(-1e-12 * (1.0 + C.norm()), C.dot(d) / d.norm());
}

}  // namespace dmpfield::test
