// SPDX-License-Identifier: BSD-3-Clause
// The DMP workloads of tests/bench/peers.py, in the library API that today's tree and the
// 790ad77 tree share, so that one source compiled the same way (peers.py: -O3 -DNDEBUG against
// the tree's src/dmp and src/demo) times both: a 7-D DMP learned from 10 s at 1 kHz of sin(t)
// with N 100 and N 1000, one 1 ms step; a 6-DOF DMP (position + quaternion, N 100) learned from
// a straight line at constant orientation, one step. Prints one JSON object (us per step, ms per
// fit; median of 7 batches, in CPU time of the process, so that time spent preempted by other
// load on the machine is not counted). Not a test: timing depends on the machine and its load.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "dmpfield/demo/generators.hpp"
#include "dmpfield/dmp/discrete_dmp.hpp"
#include "dmpfield/dmp/pose_dmp.hpp"

using namespace dmpfield;

namespace {

double now() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

double per_call_ns(int calls, int repeats, const std::function<void()>& f) {
  std::vector<double> batches;
  for (int r = 0; r < repeats; ++r) {
    const double start = now();
    for (int i = 0; i < calls; ++i) f();
    batches.push_back((now() - start) / calls * 1e9);
  }
  std::sort(batches.begin(), batches.end());
  return batches[batches.size() / 2];
}

void joint7(int n_basis) {
  DmpParameters p;
  p.n_basis = n_basis;
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(7);
  const Eigen::VectorXd zeros = Eigen::VectorXd::Zero(7);
  const Trajectory demo = sine_trajectory(ones, ones / (2 * M_PI), zeros, zeros, 10.0, 0.001);
  const double fit = per_call_ns(3, 7, [&] { DiscreteDmp dmp(p, demo); });
  const DiscreteDmp dmp(p, demo);
  DiscreteDmpRollout rollout(dmp);
  const double step = per_call_ns(100000, 7, [&] {
    if (rollout.time() > 10.0) rollout.reset(dmp.demo_start(), dmp.demo_start_velocity());
    rollout.step(0.001);
  });
  std::printf("\"joint7_N%d_step_us\": %.5g, \"joint7_N%d_fit_ms\": %.5g, ", n_basis, step * 1e-3,
              n_basis, fit * 1e-6);
}

void cart6() {
  DmpParameters p;
  p.n_basis = 100;
  Trajectory position;
  position.t = Eigen::VectorXd::LinSpaced(10001, 0.0, 10.0);
  position.y.resize(10001, 3);
  const Eigen::Vector3d start(0.4, -0.2, 0.8), goal(-0.2, 0.4, 1.0);
  for (int i = 0; i < 10001; ++i) {
    position.y.row(i) = (start + (goal - start) * (position.t[i] / 10.0)).transpose();
  }
  const Eigen::Quaterniond q0 =
      Eigen::Quaterniond(0.68512454, -0.17494102, 0.68512454, -0.17494102).normalized();
  const OrientationTrajectory orientation =
      slerp_trajectory(q0, q0, 10.0, 0.001, SlerpTimeLaw::kLinear);
  const double fit = per_call_ns(3, 7, [&] { PoseDmp dmp(p, position, orientation); });
  const PoseDmp dmp(p, position, orientation);
  PoseDmpRollout rollout(dmp);
  const double step = per_call_ns(100000, 7, [&] {
    if (rollout.time() > 10.0) {
      rollout.reset(start, Eigen::Vector3d::Zero(), q0, Eigen::Vector3d::Zero());
    }
    rollout.step(0.001);
  });
  std::printf("\"cart6_N100_step_us\": %.5g, \"cart6_N100_fit_ms\": %.5g", step * 1e-3, fit * 1e-6);
}

}  // namespace

int main() {
  std::printf("{");
  joint7(100);
  joint7(1000);
  cart6();
  std::printf("}\n");
  return 0;
}
