// SPDX-License-Identifier: BSD-3-Clause
// Issue #22's measurements of the DMP alone (Eigen and the core library only): the step's flop
// count against one core's peak, and dmp-bench --sweep (step and fit cost against N, dimensions
// and samples, each beside the code it replaced). Included by dmp_bench.cpp, which adds the
// whole-arm tick's curve. Not a test: timing depends on the machine and its load.
#pragma once

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "dmp/dense_reference.hpp"
#include "dmpfield/demo/generators.hpp"
#include "dmpfield/dmp/discrete_dmp.hpp"

namespace dmpfield::bench {

inline double seconds_now() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

// Median over `repeats` batches of the time per call of f (ns).
inline double median_ns(int calls, int repeats, const std::function<void()>& f) {
  std::vector<double> batches;
  for (int r = 0; r < repeats; ++r) {
    const double start = seconds_now();
    for (int i = 0; i < calls; ++i) f();
    batches.push_back((seconds_now() - start) / calls * 1e9);
  }
  std::sort(batches.begin(), batches.end());
  return batches[batches.size() / 2];
}

// Flops of one 1 ms step of a D-dimensional DMP with the activations on a window of W basis
// functions (BasisFunctions::window_size(), inside the centres), by this count: per basis
// function 3 for the exponent -h (x - c)^2, 1 to subtract the largest, kExpFlops for the
// exponential, 1 for the sum and 1 to normalise; per dimension 2 W for the weighted sum, 1 for
// the factor g x and 14 for the transformation system's sub-step; 2 for the gate factor and the
// phase. kExpFlops = 20 counts the exponential as the ~20 arithmetic operations of a vectorised
// polynomial exp (range reduction and a degree-11 polynomial); a table or the binary search are
// not counted. The useful flops: the lanes that pad the window to a multiple of four (the
// forcing term's vectors) are computed but not counted.
inline constexpr double kExpFlops = 20.0;
inline double step_flops(int window, int dims) {
  return window * (3.0 + 1.0 + kExpFlops + 1.0 + 1.0) + dims * (2.0 * window + 1.0 + 14.0) + 2.0;
}

// One core's peak as this build can reach it: 16 independent multiply-add chains on Eigen
// packets (the build's SIMD width: SSE2, 2 doubles, no FMA unless the compiler is told), GFLOP/s.
inline double measured_peak_gflops() {
  using Block = Eigen::Array<double, 32, 1>;
  volatile double volatile_seed = 1.0;
  const double seed = volatile_seed;  // not known to the compiler: the chains are not folded
  Block a = Block::Constant(seed * 0.999999), b = Block::Constant(seed * 1e-9);
  Block acc = Block::Constant(seed);
  const long iterations = 2000000;
  std::vector<double> rates;
  for (int r = 0; r < 5; ++r) {
    const double start = seconds_now();
    for (long i = 0; i < iterations; ++i) acc = acc * a + b;
    rates.push_back(2.0 * 32 * iterations / (seconds_now() - start) * 1e-9);
  }
  volatile double sink = acc.sum();
  (void)sink;
  std::sort(rates.begin(), rates.end());
  return rates.back();
}

// The nominal peak of one core of this CPU: 16 double flops a cycle (two 256-bit FMA units,
// AVX2) at the clock /proc/cpuinfo reports; 0 when it reports none.
inline double nominal_peak_gflops() {
  std::FILE* f = std::fopen("/proc/cpuinfo", "r");
  if (f == nullptr) return 0.0;
  char line[512];
  double mhz = 0.0;
  while (std::fgets(line, sizeof(line), f) != nullptr) {
    if (std::sscanf(line, "cpu MHz : %lf", &mhz) == 1) break;
    if (std::strncmp(line, "cpu MHz", 7) == 0) {
      const char* colon = std::strchr(line, ':');
      if (colon != nullptr && std::sscanf(colon + 1, "%lf", &mhz) == 1) break;
    }
  }
  std::fclose(f);
  return 16.0 * mhz * 1e-3;
}

// The fit as it was before the banded solve (kept for the sweep's "before" line): the normal
// equations from the windowed activations into a dense N x N matrix, Eigen's LDL^T.
inline Eigen::MatrixXd dense_fit(const BasisFunctions& basis, const Eigen::VectorXd& x,
                                 const Eigen::MatrixXd& F, double regularization) {
  const int n = basis.size();
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, F.cols());
  BasisFunctions::Active active;
  for (int j = 0; j < x.size(); ++j) {
    basis.activations(x[j], active);
    for (int a = 0; a < active.count; ++a) {
      const double phi_a = x[j] * active.phi[a];
      rhs.row(active.first + a) += phi_a * F.row(j);
      for (int b = 0; b < active.count; ++b) {
        normal(active.first + a, active.first + b) += phi_a * x[j] * active.phi[b];
      }
    }
  }
  normal.diagonal().array() += regularization * normal.diagonal().maxCoeff() + 1e-300;
  return normal.ldlt().solve(rhs);
}

// One point of a sweep: a D-dimensional sin(t) demonstration of `samples` samples over 10 s, N
// basis functions: the step (us; N <= kMaxBasisFunctions, a DiscreteDmpRollout), the fit alone
// (fit_forcing_weights on the targets, ms), the whole learning (DiscreteDmp, ms), the dense fit
// of before (ms, N <= 1000) and the step of before (us, test::DenseReferenceRollout: all N
// activations).
struct SweepPoint {
  double step_us = NAN, fit_ms = NAN, learn_ms = NAN, dense_fit_ms = NAN, dense_step_us = NAN;
};

inline SweepPoint sweep_point(int n_basis, int dims, int samples) {
  SweepPoint point;
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(dims);
  const Eigen::VectorXd zeros = Eigen::VectorXd::Zero(dims);
  const Trajectory demo = with_derivatives(
      sine_trajectory(ones, ones / (2 * M_PI), zeros, zeros, 10.0, 10.0 / (samples - 1)));
  DmpParameters p;
  p.n_basis = std::min(n_basis, kMaxBasisFunctions);
  const Eigen::VectorXd x = demonstration_phases(demo.t, p.alpha_x);
  const Eigen::MatrixXd F = DiscreteDmp::forcing_targets(p, demo);
  const BasisFunctions basis(n_basis, p.alpha_x);
  const int repeats = samples >= 50000 ? 3 : 5;
  point.fit_ms = 1e-6 * median_ns(1, repeats, [&] {
                   fit_forcing_weights(basis, x, F, Regression::kLeastSquares, p.regularization);
                 });
  if (n_basis <= 1000) {
    point.dense_fit_ms =
        1e-6 * median_ns(1, n_basis >= 500 ? 1 : 3, [&] { dense_fit(basis, x, F, 1e-9); });
  }
  if (n_basis <= kMaxBasisFunctions) {
    point.learn_ms = 1e-6 * median_ns(1, repeats, [&] { DiscreteDmp dmp(p, demo); });
    const DiscreteDmp dmp(p, demo);
    DiscreteDmpRollout rollout(dmp);
    point.step_us = 1e-3 * median_ns(20000, 5, [&] {
                      if (rollout.time() > 10.0) {
                        rollout.reset(dmp.demo_start(), dmp.demo_start_velocity());
                      }
                      rollout.step(0.001);
                    });
    test::DenseReferenceRollout before(dmp);
    point.dense_step_us = 1e-3 * median_ns(n_basis >= 500 ? 2000 : 10000, 5, [&] {
                            if (before.time() > 10.0) before.reset();
                            before.step(0.001);
                          });
  }
  return point;
}

inline void print_sweep_row(const char* curve, int value, const SweepPoint& point,
                            std::string& json) {
  std::printf(
      "%-10s %7d  step %9.3f us  fit %9.3f ms  learn %9.3f ms  dense fit %9.3f ms  dense step "
      "%9.3f us\n",
      curve, value, point.step_us, point.fit_ms, point.learn_ms, point.dense_fit_ms,
      point.dense_step_us);
  std::fflush(stdout);
  char row[256];
  const auto number = [](double v) {
    return std::isnan(v) ? std::string("null") : std::to_string(v);
  };
  std::snprintf(row, sizeof(row), "%s[%d, %s, %s, %s, %s, %s]", json.back() == '[' ? "" : ", ",
                value, number(point.step_us).c_str(), number(point.fit_ms).c_str(),
                number(point.learn_ms).c_str(), number(point.dense_fit_ms).c_str(),
                number(point.dense_step_us).c_str());
  json += row;
}

// dmp-bench --sweep: step and fit against N (D 7, 10 001 samples), against D (N 100, 10 001
// samples), against the samples (N 100, D 7), then `tick(count)` (the whole-arm tick, us, and the
// same on the reference path of before) against the obstacles near the arm, 0 to 64. The last
// line is one JSON object: per DMP curve a list of [x, step_us, fit_ms, learn_ms, dense_fit_ms,
// dense_step_us] (null where not measured), and "obstacles": [count, tick_us, reference_tick_us].
inline void sweep(const std::function<std::pair<double, double>(int)>& tick) {
  std::vector<std::string> curves;
  std::string json = "\"N\": [";
  for (int n : {10, 20, 50, 100, 200, 500, 1000, 2000}) {
    print_sweep_row("N", n, sweep_point(n, 7, 10001), json);
  }
  curves.push_back(json + "]");
  json = "\"dimensions\": [";
  for (int d : {1, 2, 4, 7, 10, 15, 20, 30}) {
    print_sweep_row("dimensions", d, sweep_point(100, d, 10001), json);
  }
  curves.push_back(json + "]");
  json = "\"samples\": [";
  for (int t : {1001, 2001, 5001, 10001, 20001, 50001, 100001}) {
    print_sweep_row("samples", t, sweep_point(100, 7, t), json);
  }
  curves.push_back(json + "]");
  json = "\"obstacles\": [";
  for (int count : {0, 1, 2, 4, 8, 16, 24, 32, 48, 64}) {
    const auto [fast, reference] = tick(count);
    std::printf("%-10s %7d  tick %9.3f us  reference path (before) %9.3f us\n", "obstacles", count,
                fast, reference);
    std::fflush(stdout);
    char row[96];
    std::snprintf(row, sizeof(row), "%s[%d, %.6f, %.6f]", count == 0 ? "" : ", ", count, fast,
                  reference);
    json += row;
  }
  curves.push_back(json + "]");
  std::printf(
      "{\"columns\": [\"x\", \"step_us\", \"fit_ms\", \"learn_ms\", \"dense_fit_ms\", "
      "\"dense_step_us\"], \"obstacles_columns\": [\"count\", \"tick_us\", \"reference_tick_us\"]");
  for (const std::string& curve : curves) std::printf(", %s", curve.c_str());
  std::printf("}\n");
}

}  // namespace dmpfield::bench
