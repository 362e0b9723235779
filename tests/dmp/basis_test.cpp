// SPDX-License-Identifier: BSD-3-Clause
// Basis functions, forcing term and parameter validation (report eq. 1.3-1.6).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "dmpfield/dmp/basis_functions.hpp"
#include "dmpfield/dmp/forcing_term.hpp"
#include "dmpfield/dmp/parameters.hpp"
#include "dmpfield/dmp/window_exp.hpp"
#include "test_support.hpp"

using namespace dmpfield;

static void centers_and_widths_follow_eq_1_5_and_1_6(void**) {
  const int n = 10;
  const double alpha_x = 2.0;
  const BasisFunctions basis(n, alpha_x);
  ASSERT_NEAR(basis.centers()[0], 1.0, 1e-15);
  ASSERT_NEAR(basis.centers()[n - 1], std::exp(-alpha_x), 1e-15);
  for (int i = 0; i < n; ++i) {
    ASSERT_NEAR(basis.centers()[i], std::exp(-alpha_x * i / (n - 1.0)), 1e-15);
  }
  for (int i = 0; i + 1 < n; ++i) {
    const double spacing = basis.centers()[i + 1] - basis.centers()[i];
    ASSERT_NEAR(basis.widths()[i] * spacing * spacing, 1.0, 1e-12);
  }
  ASSERT_NEAR(basis.widths()[n - 1], basis.widths()[n - 2], 0.0);
  // With tau = T the centres are the phases at evenly spaced times t_i = (i - 1) T / (N - 1).
  for (int i = 0; i < n; ++i) {
    const double t_over_tau = -std::log(basis.centers()[i]) / alpha_x;
    ASSERT_NEAR(t_over_tau, i / (n - 1.0), 1e-12);
  }
}

static void windowed_activations_match_dense(void**) {
  for (int n : {2, 5, 100, 1000}) {
    const BasisFunctions basis(n, 1.0);
    Eigen::VectorXd dense(n);
    BasisFunctions::Active active;
    for (double x : {1.2, 1.0, 0.9, 0.5, 0.3679, 0.2, 1e-3, 0.0}) {
      basis.activations(x, dense);
      basis.activations(x, active);
      ASSERT_BELOW(active.count, BasisFunctions::kMaxActive);
      double sum = 0.0;
      for (int i = 0; i < n; ++i) {
        const int k = i - active.first;
        const double windowed = (k >= 0 && k < active.count) ? active.phi[k] : 0.0;
        ASSERT_NEAR(windowed, dense[i], 1e-15);
        sum += windowed;
      }
      ASSERT_NEAR(sum, 1.0, 1e-14);
    }
  }
}

// The nearest centre (EQUATIONS.md, "Windowed basis") has the largest exponent, and the walk
// from any hint finds the same one as the binary search.
static void nearest_center_from_any_hint_has_the_largest_exponent(void**) {
  for (int n : {2, 3, 17, 100, 1000}) {
    for (double alpha_x : {1.0, 4.0}) {
      const BasisFunctions basis(n, alpha_x);
      const double lowest = basis.centers()[n - 1];
      for (int s = 0; s <= 4000; ++s) {
        const double x = std::max(0.0, lowest - 0.05 + (1.1 - lowest) * s / 4000.0);
        const int k = basis.nearest_center(x, -1);
        double best = -INFINITY;
        for (int i = 0; i < n; ++i) {
          const double d = x - basis.centers()[i];
          best = std::max(best, -basis.widths()[i] * d * d);
        }
        const double d = x - basis.centers()[k];
        ASSERT_NEAR(-basis.widths()[k] * d * d, best, 1e-12 * std::max(1.0, std::fabs(best)));
        for (int hint : {0, k - 3, k - 1, k, k + 1, k + 5, n - 1, n + 2}) {
          assert_int_equal(basis.nearest_center(x, hint), k);
          int cell = hint;
          assert_int_equal(basis.window_start(x, cell), basis.window_start(x));
        }
      }
    }
  }
}

// evaluate(x, f, cell), the step's padded window, against the sum over all N normalised
// activations, along a rollout's phases (the hint carried from step to step) and past tau.
static void forcing_with_a_cell_matches_the_dense_sum(void**) {
  for (int n : {2, 5, 18, 100, 1000}) {
    for (int dims : {1, 7, 9}) {
      const BasisFunctions basis(n, 1.0);
      Eigen::MatrixXd weights(n, dims);
      for (int i = 0; i < n; ++i) {
        for (int d = 0; d < dims; ++d) weights(i, d) = std::sin(0.37 * i + 1.3 * d) * (1 + d);
      }
      const ForcingTerm forcing(basis, weights, ForcingGate::kNone, 0.005);
      Eigen::VectorXd phi(n), f(dims), g(dims);
      int cell = 0;
      for (int s = 0; s <= 3000; ++s) {
        const double x = std::exp(-1.5 * s / 3000.0);
        forcing.evaluate(x, f, cell);
        forcing.evaluate(x, g);
        assert_true((f.array() == g.array()).all());
        basis.activations(x, phi);
        const Eigen::VectorXd dense = x * (weights.transpose() * phi);
        ASSERT_BELOW((f - dense).cwiseAbs().maxCoeff(), 1e-14 * weights.cwiseAbs().maxCoeff());
      }
    }
  }
}

static void no_nan_past_the_last_center(void**) {
  // N = 100, alpha_x = 1: h ~ 2.4e4, so every psi_i underflows for x well below c_N = e^-1.
  const BasisFunctions basis(100, 1.0);
  ASSERT_BELOW(basis.psi(99, 0.0), 1e-300);
  Eigen::VectorXd phi(100);
  for (double x : {0.3, 0.1, 1e-6, 0.0}) {
    basis.activations(x, phi);
    assert_true(phi.allFinite());
    ASSERT_NEAR(phi.sum(), 1.0, 1e-14);
    ASSERT_NEAR(phi[99], 1.0, 1e-12);  // the last centre takes all the weight
  }
  ForcingTerm forcing(basis, Eigen::MatrixXd::Constant(100, 2, 3.0), ForcingGate::kNone, 0.1);
  Eigen::VectorXd f(2);
  forcing.evaluate(1e-3, f);
  ASSERT_NEAR(f[0], 3.0 * 1e-3, 1e-15);  // x * sum(w phi) with all w = 3
}

static void forcing_gate_leaves_t_below_tau_untouched(void**) {
  const double alpha_x = 0.5;
  const BasisFunctions basis(20, alpha_x);
  const ForcingTerm gated(basis, Eigen::MatrixXd::Ones(20, 1), ForcingGate::kAfterTau, 0.1);
  const ForcingTerm plain(basis, Eigen::MatrixXd::Ones(20, 1), ForcingGate::kNone, 0.1);
  Eigen::VectorXd a(1), b(1);
  for (double s = 0.0; s <= 1.0; s += 0.01) {  // s = t / tau
    const double x = std::exp(-alpha_x * s);
    gated.evaluate(x, a);
    plain.evaluate(x, b);
    ASSERT_NEAR(a[0], b[0], 0.0);
  }
  double previous = 1.0;
  for (double s = 1.0; s <= 1.2; s += 0.001) {  // closes monotonically over 0.1 tau
    const double g = gated.gate(std::exp(-alpha_x * s));
    ASSERT_BELOW(g, previous + 1e-15);
    previous = g;
  }
  ASSERT_NEAR(gated.gate(std::exp(-alpha_x * 1.1)), 0.0, 1e-12);
  ASSERT_NEAR(gated.gate(std::exp(-alpha_x * 1.05)), 0.5, 0.05);  // smoothstep in x, near-even in t
}

static void expect_message(const DmpParameters& p, const char* needle) {
  dmpfield::test::expect_throw<std::invalid_argument>([&] { p.validate(); }, {needle});
}

static void invalid_parameters_are_named(void**) {
  DmpParameters p;
  p.n_basis = 1;
  expect_message(p, "n_basis = 1: expected an integer in [2, 1000]");
  p.n_basis = 100000000;  // learning would need an N x N matrix of 80 PB
  expect_message(p, "expected an integer in [2, 1000]");
  p = DmpParameters();
  p.alpha_z = 0.0;
  expect_message(p, "alpha_z = 0");
  p = DmpParameters();
  p.alpha_x = -1.0;
  expect_message(p, "alpha_x = -1");
  p = DmpParameters();
  p.beta_z = -2.0;
  expect_message(p, "beta_z = -2");
  p = DmpParameters();
  p.substeps = 0;
  expect_message(p, "substeps = 0");
  p = DmpParameters();
  p.gate_window = 0.0;
  expect_message(p, "gate_window = 0");
  p = DmpParameters();
  p.alpha_z = NAN;
  expect_message(p, "alpha_z = nan");
  ASSERT_NEAR(DmpParameters().beta(), DmpParameters().alpha_z / 4.0, 0.0);
}

static void least_squares_fits_a_smooth_target(void**) {
  const BasisFunctions basis(30, 1.0);
  const int T = 2000;
  Eigen::VectorXd x(T);
  Eigen::MatrixXd F(T, 2);
  for (int j = 0; j < T; ++j) {
    x[j] = std::exp(-1.0 * j / (T - 1.0));
    F(j, 0) = x[j] * std::sin(6.0 * x[j]);
    F(j, 1) = x[j] * (x[j] - 0.5);
  }
  for (Regression regression : {Regression::kLeastSquares, Regression::kLocallyWeighted}) {
    const Eigen::MatrixXd w = fit_forcing_weights(basis, x, F, regression, 1e-12);
    const ForcingTerm forcing(basis, w, ForcingGate::kNone, 0.1);
    Eigen::VectorXd f(2);
    double worst = 0.0;
    for (int j = 0; j < T; ++j) {
      forcing.evaluate(x[j], f);
      worst = std::max(worst, (f.transpose() - F.row(j)).cwiseAbs().maxCoeff());
    }
    // Normalised RBFs form a partition of unity: the error scales with the centre spacing (~0.02).
    ASSERT_BELOW(worst, regression == Regression::kLeastSquares ? 2e-2 : 0.2);
  }
}

// window_exp (EQUATIONS.md, "Window exponential") against std::exp over the window exponents'
// range, on the dispatched path (AVX2 + FMA where the CPU has both) and on the scalar one, in
// ulps of std::exp's result; an odd count exercises the padded tail. Below the floor, the
// result is exp(floor): zero next to the window's largest term.
static void window_exp_is_within_two_ulp_of_std_exp(void**) {
  constexpr int kCount = 20001;
  std::vector<double> y(kCount), v(kCount);
  for (int i = 0; i < kCount; ++i) {
    // Dense near 0 (the large terms), spread down to the floor.
    const double s = static_cast<double>(i) / (kCount - 1);
    y[i] = -708.0 * s * s * s;
  }
  v = y;
  window_exp(v.data(), kCount);
  double worst = 0.0, worst_scalar = 0.0;
  for (int i = 0; i < kCount; ++i) {
    const double e = std::exp(y[i]);
    const double ulp = std::nextafter(e, INFINITY) - e;
    worst = std::max(worst, std::fabs(v[i] - e) / ulp);
    worst_scalar = std::max(worst_scalar, std::fabs(detail::window_exp_one(y[i]) - e) / ulp);
  }
  std::printf("window_exp: %.3g ulp (dispatched), %.3g ulp (scalar)\n", worst, worst_scalar);
  // At most 2 ulp (measured: 2 on the AVX2 path, 1 on the scalar one).
  ASSERT_BELOW(worst, 2.01);
  ASSERT_BELOW(worst_scalar, 2.01);
  double below[3] = {-800.0, -1e6, -INFINITY};
  window_exp(below, 3);
  for (double b : below) assert_true(b >= 0.0 && b <= std::exp(kWindowExpFloor) * 1.000001);
}

DMPFIELD_TEST_MAIN(cmocka_unit_test(centers_and_widths_follow_eq_1_5_and_1_6),
                   cmocka_unit_test(windowed_activations_match_dense),
                   cmocka_unit_test(nearest_center_from_any_hint_has_the_largest_exponent),
                   cmocka_unit_test(forcing_with_a_cell_matches_the_dense_sum),
                   cmocka_unit_test(no_nan_past_the_last_center),
                   cmocka_unit_test(forcing_gate_leaves_t_below_tau_untouched),
                   cmocka_unit_test(invalid_parameters_are_named),
                   cmocka_unit_test(least_squares_fits_a_smooth_target),
                   cmocka_unit_test(window_exp_is_within_two_ulp_of_std_exp))
