// SPDX-License-Identifier: BSD-3-Clause
// The real-time step (fixed windows of the basis, vector exponentials, the decay factor kept,
// coupling-free step(dt), one shared activation for both parts of a pose) against a reference
// integrator kept here: every one of the N activations (BasisFunctions::activations(x, phi)),
// the gate, the decay exp(-alpha_x h / tau) recomputed every step, and the semi-implicit Euler
// sub-step of EQUATIONS.md as it was written before. The rollouts must agree to 1e-12 (largest
// position difference over the motion's amplitude; EQUATIONS.md "Windowed basis").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "dmp/dense_reference.hpp"
#include "dmpfield/demo/generators.hpp"
#include "dmpfield/dmp/discrete_dmp.hpp"
#include "dmpfield/dmp/pose_dmp.hpp"
#include "dmpfield/dmp/quaternion.hpp"
#include "test_support.hpp"

using namespace dmpfield;

namespace {

// Steps the reference and the library side by side for `steps` steps of dt (coupling C from
// `coupling(k)`), returns the largest |y - y_ref| over the amplitude |g - y0|.
template <class Coupling>
double discrete_difference(const DiscreteDmp& dmp, int steps, double dt, Coupling&& coupling) {
  const int dims = dmp.dimensions();
  DiscreteDmpRollout rollout(dmp);
  dmpfield::test::DenseReferenceRollout reference(dmp);
  double worst = 0.0;
  const double amplitude =
      std::max((dmp.demo_goal() - dmp.demo_start()).cwiseAbs().maxCoeff(), 1e-9);
  for (int k = 0; k < steps; ++k) {
    const Eigen::VectorXd C = coupling(k, dims);
    reference.step(dt, C);
    if (C.isZero(0.0)) {
      rollout.step(dt);
    } else {
      rollout.step(dt, C);
    }
    worst = std::max(worst,
                     (rollout.position() - reference.position()).cwiseAbs().maxCoeff() / amplitude);
  }
  return worst;
}

void expect_close(const std::string& what, double difference) {
  std::printf("%s: largest difference %.3g of the amplitude\n", what.c_str(), difference);
  ASSERT_BELOW(difference, 1e-12);
}

}  // namespace

// 7-D sine (dmp-bench's workload) at N 10, 100, 1000, with and without coupling, 1 and 3
// sub-steps, gates and scaling; past t = tau (x below the last centre: the growing window).
static void discrete_rollouts_match_the_dense_reference(void**) {
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(7);
  const Eigen::VectorXd zeros = Eigen::VectorXd::Zero(7);
  const Trajectory sine = sine_trajectory(ones, ones / (2 * M_PI), zeros, zeros, 10.0, 0.001);
  const auto none = [](int, int dims) { return Eigen::VectorXd::Zero(dims).eval(); };
  const auto wave = [](int k, int dims) {
    return Eigen::VectorXd::Constant(dims, 2.0 * std::sin(0.01 * k)).eval();
  };
  for (int n : {10, 100, 1000}) {
    for (int substeps : {1, 3}) {
      DmpParameters p;
      p.n_basis = n;
      p.substeps = substeps;
      const DiscreteDmp dmp(p, sine);
      const std::string what =
          "7-D sine, N " + std::to_string(n) + ", " + std::to_string(substeps) + " sub-steps";
      expect_close(what, discrete_difference(dmp, 12000, 0.001, none));
      expect_close(what + ", coupled", discrete_difference(dmp, 12000, 0.001, wave));
    }
  }
  DmpParameters p;
  p.n_basis = 200;
  p.alpha_x = 3.0;
  p.forcing_gate = ForcingGate::kAfterTau;
  const Trajectory cubic = min_accel_trajectory(zeros, ones, zeros, zeros, 2.0, 0.001);
  expect_close("7-D min_accel, N 200, alpha_x 3, gate after tau",
               discrete_difference(DiscreteDmp(p, cubic), 3000, 0.001, none));
}

// The 6-DOF pose: both parts from one activation per sub-step, against each part alone on the
// dense reference (position) and against a QuaternionDmpRollout's own evaluation (orientation).
static void pose_rollout_matches_its_parts(void**) {
  DmpParameters p;
  p.n_basis = 100;
  p.forcing_gate = ForcingGate::kAfterTau;
  const Trajectory position =
      min_accel_trajectory(Eigen::Vector3d(0.4, -0.2, 0.8), Eigen::Vector3d(-0.2, 0.4, 1.0),
                           Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 10.0, 0.001);
  const OrientationTrajectory orientation =
      slerp_trajectory(Eigen::Quaterniond::Identity(),
                       Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ())), 10.0,
                       0.001, SlerpTimeLaw::kCubic);
  const PoseDmp dmp(p, position, orientation);
  PoseDmpRollout pose(dmp);
  DiscreteDmpRollout alone(dmp.position());
  QuaternionDmpRollout turn(dmp.orientation());
  double worst_position = 0.0, worst_angle = 0.0;
  for (int k = 0; k < 11000; ++k) {
    pose.step(0.001);
    alone.step(0.001);
    turn.step(0.001);
    worst_position = std::max(
        worst_position, (pose.position().position() - alone.position()).cwiseAbs().maxCoeff());
    worst_angle =
        std::max(worst_angle, angle_between(pose.orientation().orientation(), turn.orientation()));
  }
  expect_close("pose position vs its part alone", worst_position);
  expect_close("pose orientation vs its part alone (rad)", worst_angle);
  expect_close("pose position part vs the dense reference",
               discrete_difference(dmp.position(), 11000, 0.001, [](int, int dims) {
                 return Eigen::VectorXd::Zero(dims).eval();
               }));
}

DMPFIELD_TEST_MAIN(cmocka_unit_test(discrete_rollouts_match_the_dense_reference),
                   cmocka_unit_test(pose_rollout_matches_its_parts))
