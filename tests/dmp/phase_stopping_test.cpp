// SPDX-License-Identifier: BSD-3-Clause
// Phase stopping (Ijspeert et al. 2013; EQUATIONS.md, "Phase stopping"): the slow-down factor
// s = 1 + alpha_p |y~ - y|^2 scales tau of the canonical and the transformation systems.
// - gain 0: every rollout (discrete, quaternion, pose) equal to the last bit to the step as it
//   was written before phase stopping (a reference integrator kept here, same arithmetic);
// - the phase rate -alpha_x x / (s tau) falls to 0 as the error grows, and so does the DMP's
//   speed;
// - a DMP slowed by an arm held still for a while waits for it (its distance to the held arm
//   stays bounded), keeps its path and reaches its goal once the error vanishes;
// - bad factors are rejected without a change.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "dmpfield/demo/generators.hpp"
#include "dmpfield/dmp/canonical_system.hpp"
#include "dmpfield/dmp/discrete_dmp.hpp"
#include "dmpfield/dmp/pose_dmp.hpp"
#include "dmpfield/dmp/quaternion.hpp"
#include "dmpfield/dmp/quaternion_dmp.hpp"
#include "test_support.hpp"

using namespace dmpfield;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Trajectory demo_2d() {
  return min_accel_trajectory(Eigen::Vector2d(-3, 2), Eigen::Vector2d(3, -2),
                              Eigen::Vector2d(-1, 0), Eigen::Vector2d(0, 0), 5.0, 0.001);
}

OrientationTrajectory turn_demo() {
  return slerp_trajectory(
      Eigen::Quaterniond::Identity(),
      Eigen::Quaterniond(Eigen::AngleAxisd(1.5, Eigen::Vector3d(1, 2, 0.5).normalized())), 5.0,
      0.001, SlerpTimeLaw::kCubic);
}

Trajectory position_demo() {
  return min_accel_trajectory(Eigen::Vector3d(0.4, -0.2, 0.8), Eigen::Vector3d(-0.2, 0.4, 1.0),
                              Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 5.0, 0.001);
}

// The errors a gain of 0 must ignore: none, small, large, infinite.
const double kSquaredErrors[] = {0.0, 1e-6, 1.0, 1e12, kInf};

// The position sub-step as written before phase stopping (EQUATIONS.md, semi-implicit Euler),
// on the library's forcing term: the same operations in the same order.
struct DiscreteReference {
  const DiscreteDmp& dmp;
  Eigen::VectorXd y, z, f;
  double x = 1.0;
  explicit DiscreteReference(const DiscreteDmp& d)
      : dmp(d),
        y(d.demo_start()),
        z(d.demo_duration() * d.demo_start_velocity()),
        f(d.dimensions()) {}
  void step(double dt, const Eigen::VectorXd& C) {
    const DmpParameters& p = dmp.parameters();
    const double tau = dmp.demo_duration();
    const double h = dt / p.substeps;
    const double decay = std::exp(-p.alpha_x * (dt / p.substeps) / tau);
    for (int s = 0; s < p.substeps; ++s) {
      dmp.forcing().evaluate(x, f);
      for (int d = 0; d < dmp.dimensions(); ++d) {
        double force = p.alpha_z * (p.beta() * (dmp.demo_goal()[d] - y[d]) - z[d]) + 1.0 * f[d];
        force += C[d];
        // The rollout's arithmetic: products with 1 / tau in place of the quotients.
        const double inverse_tau = 1.0 / tau;
        const double dz = force * inverse_tau;
        z[d] += h * dz;
        y[d] += (h * inverse_tau) * z[d];
      }
      x *= decay;
    }
  }
};

// The orientation sub-step as written before phase stopping.
struct QuaternionReference {
  const QuaternionDmp& dmp;
  Eigen::Quaterniond q;
  Eigen::Vector3d eta;
  double x = 1.0;
  explicit QuaternionReference(const QuaternionDmp& d)
      : dmp(d), q(d.demo_start()), eta(d.demo_duration() * d.demo_start_velocity()) {}
  void step(double dt, const Eigen::Vector3d& C) {
    const DmpParameters& p = dmp.parameters();
    const double tau = dmp.demo_duration();
    const double h = dt / p.substeps;
    const double decay = std::exp(-p.alpha_x * (dt / p.substeps) / tau);
    for (int s = 0; s < p.substeps; ++s) {
      Eigen::Vector3d f;
      dmp.forcing().evaluate(x, f);
      const Eigen::Vector3d deta =
          (p.alpha_z * (p.beta() * rotation_error(dmp.demo_goal(), q) - eta) + f + C) / tau;
      eta += h * deta;
      q = quaternion_exp((0.5 * h / tau) * eta) * q;
      q.normalize();
      x *= decay;
    }
  }
};

// Exactly equal (==, so +0 and -0 count as equal).
bool same(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a.array() == b.array()).all();
}

}  // namespace

static void gain_zero_is_bit_identical_to_the_step_without_phase_stopping(void**) {
  for (int substeps : {1, 3}) {
    DmpParameters p;
    p.n_basis = 60;
    p.substeps = substeps;
    const DiscreteDmp dmp(p, demo_2d());
    for (double e2 : kSquaredErrors) {
      DiscreteDmpRollout rollout(dmp);
      DiscreteDmpRollout free_rollout(dmp);  // the coupling-free step(dt)
      DiscreteReference reference(dmp);
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(2);
      for (int k = 0; k < 7000; ++k) {
        const Eigen::VectorXd C = Eigen::VectorXd::Constant(2, 3.0 * std::sin(0.003 * k));
        const double s = phase_slowdown(0.0, e2);
        assert_true(s == 1.0);
        assert_int_equal(static_cast<int>(rollout.step(0.001, C, s)), 0);
        reference.step(0.001, C);
        assert_true(same(rollout.position(), reference.y));
        assert_true(rollout.phase() == reference.x);
        free_rollout.step(0.001);
      }
      assert_true(rollout.time() == free_rollout.time());
      // The coupling-free step against step(dt, 0, s) of gain 0.
      DiscreteDmpRollout zero_coupled(dmp);
      for (int k = 0; k < 7000; ++k) zero_coupled.step(0.001, zero, phase_slowdown(0.0, e2));
      assert_true(same(zero_coupled.position(), free_rollout.position()));
      assert_true(same(zero_coupled.velocity(), free_rollout.velocity()));
      assert_true(zero_coupled.phase() == free_rollout.phase());
      assert_true(zero_coupled.time() == free_rollout.time());
    }
  }
}

static void gain_zero_is_bit_identical_for_orientation_and_pose(void**) {
  DmpParameters p;
  p.n_basis = 60;
  const QuaternionDmp turn(p, turn_demo());
  const PoseDmp pose_dmp(p, position_demo(), turn_demo());
  for (double e2 : kSquaredErrors) {
    QuaternionDmpRollout rollout(turn);
    QuaternionReference reference(turn);
    PoseDmpRollout pose(pose_dmp);
    PoseDmpRollout pose_default(pose_dmp);
    for (int k = 0; k < 7000; ++k) {
      const Eigen::Vector3d C = Eigen::Vector3d(1, -2, 0.5) * std::sin(0.002 * k);
      const double s = phase_slowdown(0.0, e2, phase_slowdown(0.0, e2));
      rollout.step(0.001, C, s);
      reference.step(0.001, C);
      assert_true(rollout.orientation().coeffs() == reference.q.coeffs());
      assert_true(rollout.phase() == reference.x);
      pose.step(0.001, C, -C, s);
      pose_default.step(0.001, C, -C);
    }
    assert_true(pose.position().position() == pose_default.position().position());
    assert_true(pose.orientation().orientation().coeffs() ==
                pose_default.orientation().orientation().coeffs());
    assert_true(pose.phase() == pose_default.phase());
    assert_true(pose.time() == pose_default.time());
  }
}

static void slowdown_is_one_plus_the_weighted_squared_errors(void**) {
  ASSERT_NEAR(phase_slowdown(1e4, 1e-4), 2.0, 1e-15);
  ASSERT_NEAR(phase_slowdown(100.0, 0.01, phase_slowdown(1e4, 1e-4)), 3.0, 1e-15);
  assert_true(phase_slowdown(1.0, kInf) == kMaxPhaseSlowdown);
  assert_true(phase_slowdown(1.0, std::numeric_limits<double>::quiet_NaN()) == kMaxPhaseSlowdown);
  assert_true(phase_slowdown(1e30, 1.0) == kMaxPhaseSlowdown);
  assert_true(valid_slowdown(1.0) && valid_slowdown(kMaxPhaseSlowdown));
  assert_false(valid_slowdown(0.999) || valid_slowdown(kInf) ||
               valid_slowdown(std::numeric_limits<double>::quiet_NaN()));
}

// One step from the same state with a growing error: the phase rate is -alpha_x x / (s tau)
// (the exact decay over the step), it falls monotonically and tends to 0, and so does the speed.
static void phase_rate_falls_to_zero_as_the_error_grows(void**) {
  DmpParameters p;
  p.n_basis = 60;
  p.alpha_x = 2.0;
  const DiscreteDmp dmp(p, demo_2d());
  const QuaternionDmp turn(p, turn_demo());
  const double gain = 1e4;  // 1/m^2: s = 2 at 1 cm
  const double dt = 0.001;
  double previous_rate = kInf, previous_speed = kInf, previous_turn = kInf;
  double free_rate = 0.0, free_speed = 0.0;
  for (double error : {0.0, 1e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0, 10.0}) {
    DiscreteDmpRollout rollout(dmp);
    QuaternionDmpRollout orientation(turn);
    for (int k = 0; k < 1000; ++k) rollout.step(dt);  // part-way, moving
    for (int k = 0; k < 1000; ++k) orientation.step(dt);
    const double x0 = rollout.phase();
    const double s = phase_slowdown(gain, error * error);
    assert_int_equal(static_cast<int>(rollout.step(dt, Eigen::VectorXd::Zero(2), s)), 0);
    assert_int_equal(static_cast<int>(orientation.step(dt, Eigen::Vector3d::Zero(), s)), 0);
    const double rate = (x0 - rollout.phase()) / dt;
    const double expected = x0 * (1.0 - std::exp(-p.alpha_x * dt / (s * rollout.tau()))) / dt;
    // The decay over the step is exp(-alpha_x dt / (s tau)); the rate (x0 - x1) / dt cancels
    // digits, so it is compared to 1e-9.
    ASSERT_NEAR(rollout.phase() / x0, std::exp(-p.alpha_x * dt / (s * rollout.tau())), 1e-15);
    ASSERT_NEAR(rate, expected, 1e-12 + 1e-9 * expected);
    const double speed = rollout.velocity().norm();
    const double turning = orientation.angular_velocity().norm();
    if (error == 0.0) {
      free_rate = rate;
      free_speed = speed;
    } else {
      assert_true(rate < previous_rate);
      assert_true(speed < previous_speed);
      assert_true(turning < previous_turn);
    }
    previous_rate = rate;
    previous_speed = speed;
    previous_turn = turning;
  }
  // At 10 m (s = 1e6, the cap) the DMP is stopped: 1e-6 of its free phase rate and speed.
  ASSERT_BELOW(previous_rate, 1.01e-6 * free_rate);
  ASSERT_BELOW(previous_speed, 1.01e-6 * free_speed);
}

// A point arm that lags the DMP: held still for `hold` s, then moving toward it at up to 3 m/s
// (about twice the DMP's peak speed) until it is on it, one step late. The DMP is slowed by s = 1 +
// gain |y~ - y|^2 (the error before the step, as the planner measures it). Returns the largest |y~
// - y| during the hold and writes the DMP's and the arm's final errors to the goal.
struct HeldArmRun {
  double max_error = 0.0;
  double dmp_goal_error = 0.0;
  double arm_goal_error = 0.0;
  double path_error = 0.0;  // largest distance of the slowed DMP's positions to the free path
  double dmp_time = 0.0;
};

HeldArmRun run_with_held_arm(const DiscreteDmp& dmp, double gain, double hold, double duration) {
  const double dt = 0.001;
  HeldArmRun run;
  DiscreteDmpRollout free_rollout(dmp);
  std::vector<Eigen::VectorXd> free_path;
  for (double t = 0.0; t < duration; t += dt) {
    free_rollout.step(dt);
    free_path.push_back(free_rollout.position());
  }
  DiscreteDmpRollout rollout(dmp);
  Eigen::VectorXd arm = rollout.position();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(dmp.dimensions());
  int k = 0;
  for (double t = 0.0; t < duration; t += dt, ++k) {
    const double e2 = (arm - rollout.position()).squaredNorm();
    rollout.step(dt, zero, phase_slowdown(gain, e2));
    if (t >= hold) {
      // Toward the DMP at 3 m/s at most (it catches up), then on it one step late.
      const Eigen::VectorXd gap = rollout.position() - arm;
      arm += gap * std::min(1.0, 3.0 * dt / std::max(gap.norm(), 1e-300));
    }
    if (t < hold) run.max_error = std::max(run.max_error, std::sqrt(e2));
    if (k % 10 == 0) {
      double nearest = kInf;
      for (const Eigen::VectorXd& y : free_path) {
        nearest = std::min(nearest, (y - rollout.position()).norm());
      }
      run.path_error = std::max(run.path_error, nearest);
    }
  }
  run.dmp_goal_error = (rollout.position() - dmp.demo_goal()).norm();
  run.arm_goal_error = (arm - dmp.demo_goal()).norm();
  run.dmp_time = rollout.time();
  return run;
}

static void held_arm_slows_the_dmp_which_then_reaches_its_goal_on_its_path(void**) {
  DmpParameters p;
  p.n_basis = 60;
  p.forcing_gate = ForcingGate::kAfterTau;  // the motion ends at its goal (at DMP time ~1.5 tau)
  const DiscreteDmp dmp(p, demo_2d());      // amplitude 7.2 m over tau = 5 s
  const double hold = 2.0;                  // s: the arm held still for 0.4 tau
  const HeldArmRun off = run_with_held_arm(dmp, 0.0, hold, 15.0);
  const HeldArmRun on = run_with_held_arm(dmp, 1e4, hold, 15.0);  // 1/m^2: s = 2 at 1 cm
  // Without phase stopping the DMP runs away from the held arm (by metres); with it, it waits:
  // while the error e grows the speed falls as 1 / (1 + gain e^2), so e stays a small fraction.
  assert_true(off.max_error > 1.0);
  ASSERT_BELOW(on.max_error, 0.15);
  ASSERT_BELOW(on.max_error, 0.1 * off.max_error);
  // Once the arm follows, the error vanishes and the DMP reaches its goal, and the arm with it.
  ASSERT_BELOW(on.dmp_goal_error, 1e-3);
  ASSERT_BELOW(on.arm_goal_error, 1e-3);
  // Its DMP time lags the real time by about the hold: it waited.
  assert_true(on.dmp_time < 15.0 - 0.8 * hold);
  // The shape is kept: the slowed DMP stays on the free DMP's path (tau of both systems scaled).
  ASSERT_BELOW(on.path_error, 1e-3 * 7.2);
}

static void bad_slowdown_is_rejected_without_change(void**) {
  DmpParameters p;
  p.n_basis = 30;
  const PoseDmp pose_dmp(p, position_demo(), turn_demo());
  PoseDmpRollout pose(pose_dmp);
  DiscreteDmpRollout position(pose_dmp.position());
  QuaternionDmpRollout orientation(pose_dmp.orientation());
  for (int k = 0; k < 100; ++k) {
    pose.step(0.001);
    position.step(0.001);
    orientation.step(0.001);
  }
  const Eigen::Vector3d y = pose.position().position();
  const double x = pose.phase();
  for (double s : {0.5, 0.0, -1.0, kInf, std::numeric_limits<double>::quiet_NaN(), 2e6}) {
    assert_int_equal(
        static_cast<int>(pose.step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), s)),
        static_cast<int>(Status::kInvalidArgument));
    assert_int_equal(static_cast<int>(position.step(0.001, Eigen::VectorXd::Zero(3), s)),
                     static_cast<int>(Status::kInvalidArgument));
    assert_int_equal(static_cast<int>(orientation.step(0.001, Eigen::Vector3d::Zero(), s)),
                     static_cast<int>(Status::kInvalidArgument));
  }
  assert_true(pose.position().position() == y);
  assert_true(pose.phase() == x);
  ASSERT_NEAR(position.time(), 0.1, 1e-12);
  ASSERT_NEAR(orientation.time(), 0.1, 1e-12);
}

DMPFIELD_TEST_MAIN(cmocka_unit_test(gain_zero_is_bit_identical_to_the_step_without_phase_stopping),
                   cmocka_unit_test(gain_zero_is_bit_identical_for_orientation_and_pose),
                   cmocka_unit_test(slowdown_is_one_plus_the_weighted_squared_errors),
                   cmocka_unit_test(phase_rate_falls_to_zero_as_the_error_grows),
                   cmocka_unit_test(held_arm_slows_the_dmp_which_then_reaches_its_goal_on_its_path),
                   cmocka_unit_test(bad_slowdown_is_rejected_without_change))
