// SPDX-License-Identifier: BSD-3-Clause
// Shared helpers of the obstacle field tests (obstacle_field_test.cpp,
// obstacle_field_limits_test.cpp and coupling_methods_test.cpp): random obstacles and points, one
// obstacle's coupling term, the bound on |C| and the checks that C is finite and never points
// inward (defined in field_support.cpp, compiled into the same binary).
#pragma once

#include <Eigen/Core>
#include <random>

#include "dmpfield/coupling/obstacle_field.hpp"

namespace dmpfield::test {

double uniform(std::mt19937& rng, double low, double high);

Eigen::VectorXd random_vector(std::mt19937& rng, int dimension, double half_width);

Obstacle point_obstacle(const Eigen::VectorXd& position, FieldType field);

Obstacle random_obstacle(std::mt19937& rng, int dimension, FieldType field);

Eigen::VectorXd coupling(const Obstacle& o, const Eigen::VectorXd& x, const Eigen::VectorXd& v);

// -grad_x U by central differences of potential(), step h.
Eigen::VectorXd numeric_coupling(const Obstacle& o, const Eigen::VectorXd& x,
                                 const Eigen::VectorXd& v, double h);

// The bound |C| <= lambda |v_rel| (beta / (p max(|d|, min_distance)) + 1 / p^2) of the dynamic
// field, or eta / p^3 for the static one, with the saturated p.
double coupling_bound(const Obstacle& o, const Eigen::VectorXd& x, const Eigen::VectorXd& v);

void assert_finite(const Eigen::VectorXd& C);

// Outward along n = (x - o) / |x - o|, or zero: C . n >= 0 up to rounding.
void assert_not_inward(const Obstacle& o, const Eigen::VectorXd& x, const Eigen::VectorXd& C);

}  // namespace dmpfield::test
