// SPDX-License-Identifier: BSD-3-Clause
// The shared sections (dmp, demo, rollout, obstacles) parsed into library types, and the
// demonstration sampling of dmp-rollout (linear interpolation, slerp, held outside its span).
#include <cmath>
#include <string>

#include "dmp_rollout/experiment.hpp"
#include "dmp_rollout/rollout.hpp"
#include "dmpfield/config/obstacle_config.hpp"
#include "dmpfield/dmp/quaternion.hpp"
#include "rollout/rollout_support.hpp"

namespace {

using dmpfield::ConfigNode;
using dmpfield::Demonstration;
using dmpfield::test::expect_error;

ConfigNode parse(const std::string& text) { return ConfigNode::parse(text, "x.yaml"); }

void dmp_defaults_and_values(void**) {
  const dmpfield::DmpConfig defaults = dmpfield::parse_dmp(parse("{}")["dmp"]);
  const dmpfield::DmpParameters library;
  ASSERT_NEAR(defaults.parameters.alpha_z, library.alpha_z, 0.0);
  assert_int_equal(defaults.parameters.n_basis, library.n_basis);
  ASSERT_NEAR(defaults.time_scale, 1.0, 0.0);
  assert_true(std::isnan(defaults.parameters.beta_z));
  const dmpfield::DmpConfig c = dmpfield::parse_dmp(
      parse("dmp: {alpha_z: 40, alpha_x: 2, n_basis: 30, time_scale: 1.5, forcing_gate: after_tau,"
            " gate_window: 0.2, forcing_scaling: goal_minus_start, regression: locally_weighted,"
            " regularization: 0, substeps: 4}")["dmp"]);
  ASSERT_NEAR(c.parameters.beta(), 10.0, 0.0);
  ASSERT_NEAR(c.parameters.alpha_x, 2.0, 0.0);
  assert_int_equal(c.parameters.n_basis, 30);
  ASSERT_NEAR(c.time_scale, 1.5, 0.0);
  assert_true(c.parameters.forcing_gate == dmpfield::ForcingGate::kAfterTau);
  ASSERT_NEAR(c.parameters.gate_window, 0.2, 0.0);
  assert_true(c.parameters.forcing_scaling == dmpfield::ForcingScaling::kGoalMinusStart);
  assert_true(c.parameters.regression == dmpfield::Regression::kLocallyWeighted);
  assert_int_equal(c.parameters.substeps, 4);
  expect_error([] { dmpfield::parse_dmp(parse("dmp: {gate_window: 0}")["dmp"]); },
               "x.yaml: dmp.gate_window = 0: expected a number > 0");
  expect_error([] { dmpfield::parse_dmp(parse("dmp: {substeps: 0}")["dmp"]); },
               "x.yaml: dmp.substeps = 0: expected an integer in [1, 1000]");
}

void min_accel_demo(void**) {
  const Demonstration demo = dmpfield::parse_demonstration(
      parse("demo: {type: min_accel, start: [-3, 2], goal: [3, -2], start_velocity: [-1, 0],"
            " duration: 5.0, dt: 0.01}")["demo"]);
  assert_true(demo.position.has_value());
  assert_false(demo.orientation.has_value());
  assert_int_equal(demo.dimensions(), 2);
  assert_int_equal(demo.position->size(), 501);
  ASSERT_NEAR(demo.duration(), 5.0, 1e-12);
  ASSERT_NEAR(demo.position->y(500, 0), 3.0, 1e-12);
  ASSERT_NEAR(demo.position->dy(0, 0), -1.0, 1e-12);
  ASSERT_NEAR(demo.position->dy(500, 1), 0.0, 1e-12);
}

void min_accel_with_orientation_is_a_pose(void**) {
  const Demonstration demo = dmpfield::parse_demonstration(
      parse("demo: {type: min_accel, start: [0, 0, 0], goal: [1, 1, 1], duration: 2, dt: 0.01,"
            " start_orientation: [1, 0, 0, 0], goal_orientation: [0, 0, 0, 1], time_law: cubic}")
          ["demo"]);
  assert_true(demo.position && demo.orientation);
  assert_int_equal(demo.orientation->size(), demo.position->size());
  ASSERT_NEAR(dmpfield::angle_between(demo.orientation->q.back(), Eigen::Quaterniond(0, 0, 0, 1)),
              0.0, 1e-12);
  ASSERT_NEAR(demo.orientation->omega.row(0).norm(), 0.0, 1e-12);  // cubic: at rest
  expect_error(
      [] {
        dmpfield::parse_demonstration(
            parse("demo: {type: min_accel, start: [0, 0], goal: [1, 1],"
                  " duration: 2, start_orientation: [1, 0, 0, 0],"
                  " goal_orientation: [0, 0, 0, 1]}")["demo"]);
      },
      "x.yaml: demo.start = [0, 0]: expected a list of 3 numbers (a position with an orientation "
      "is a 3-D pose)");
  expect_error(
      [] {
        dmpfield::parse_demonstration(
            parse("demo: {type: min_accel, start: [0, 0, 0],"
                  " goal: [1, 1, 1], duration: 2,"
                  " start_orientation: [1, 0, 0, 0]}")["demo"]);
      },
      "x.yaml: demo.goal_orientation: missing key (expected a unit quaternion [w, x, y, z] (norm "
      "within 1e-5 of 1))");
}

void sine_demo(void**) {
  const Demonstration demo = dmpfield::parse_demonstration(
      parse("demo: {type: sine, amplitude: [1, 2], frequency: [0.15915494309189535, 0.5],"
            " offset: [0, 1], phase: [0, 0], duration: 3.14159265358979, dt: 0.001}")["demo"]);
  assert_int_equal(demo.dimensions(), 2);
  const int middle = (demo.position->size() - 1) / 2;  // t = pi / 2
  ASSERT_NEAR(demo.position->y(middle, 0), 1.0, 1e-6);
  ASSERT_NEAR(demo.position->y(0, 1), 1.0, 1e-12);
  expect_error(
      [] {
        dmpfield::parse_demonstration(
            parse("demo: {type: sine, amplitude: [1, 2], frequency: [1], duration: 1}")["demo"]);
      },
      "x.yaml: demo.frequency = [1]: expected a list of 2 numbers (as many as demo.amplitude)");
}

void slerp_demo(void**) {
  const Demonstration demo = dmpfield::parse_demonstration(
      parse("demo: {type: slerp, start_orientation: [0.70710678, 0, -0.70710678, 0],"
            " goal_orientation: [0.37796447, 0.75592895, 0.37796447, -0.37796447],"
            " duration: 5}")["demo"]);
  assert_false(demo.position.has_value());
  assert_int_equal(demo.dimensions(), 0);
  assert_int_equal(demo.orientation->size(), 5001);
  // A linear SLERP of 180 degrees: constant angular speed pi / 5 rad/s.
  ASSERT_NEAR(demo.orientation->omega.row(2500).norm(), M_PI / 5.0, 1e-9);
  expect_error(
      [] {
        dmpfield::parse_demonstration(
            parse("demo: {type: slerp, start: [0], duration: 1}")["demo"]);
      },
      "x.yaml: demo.start: unknown key (expected one of: type, start_orientation, "
      "goal_orientation, time_law, duration, dt)");
}

void csv_demo(void**) {
  dmpfield::test::ScratchDir scratch;
  scratch.write("p.csv", "t,x,y,z\n0,0,0,0\n0.5,0.5,0,1\n1,1,0,2\n");
  scratch.write("q.csv", "t,qw,qx,qy,qz\n0,1,0,0,0\n0.5,1,0,0,0\n1,1,0,0,0\n");
  scratch.write("q2.csv", "t,qw,qx,qy,qz\n0,1,0,0,0\n1,1,0,0,0\n2,1,0,0,0\n");
  const std::string config =
      scratch.write("c.yaml", "demo: {type: csv, path: p.csv, orientation_path: q.csv}\n");
  const Demonstration demo = dmpfield::parse_demonstration(ConfigNode::load(config)["demo"]);
  assert_int_equal(demo.dimensions(), 3);
  assert_true(demo.orientation.has_value());
  ASSERT_NEAR(demo.position->y(2, 2), 2.0, 0.0);
  const std::string longer =
      scratch.write("d.yaml", "demo: {type: csv, path: p.csv, orientation_path: q2.csv}\n");
  expect_error([&] { dmpfield::parse_demonstration(ConfigNode::load(longer)["demo"]); },
               longer +
                   ": demo.orientation_path: the orientation lasts 2 s, expected the 1 s of "
                   "demo.path");
  const std::string none = scratch.write("e.yaml", "demo: {type: csv}\n");
  expect_error([&] { dmpfield::parse_demonstration(ConfigNode::load(none)["demo"]); },
               none +
                   ": demo.path: missing key (expected a csv file of t, y1..yD (or "
                   "orientation_path, or both))");
}

void rollout_defaults_and_overrides(void**) {
  const ConfigNode root = parse(
      "demo: {type: min_accel, start: [0, 0], goal: [1, 1], duration: 2}\n"
      "rollout: {dt: 0.002, start: [0.5, 0], goal: [2, 2], start_velocity: [0, 1]}\n");
  const Demonstration demo = dmpfield::parse_demonstration(root["demo"]);
  const dmpfield::RolloutConfig defaults = dmpfield::parse_rollout(root["absent"], demo, 1.5);
  ASSERT_NEAR(defaults.dt, 0.001, 0.0);
  ASSERT_NEAR(defaults.duration, 3.0, 1e-12);
  assert_int_equal(defaults.steps(), 3000);
  assert_false(defaults.start.has_value());
  const dmpfield::RolloutConfig c = dmpfield::parse_rollout(root["rollout"], demo, 1.0);
  assert_int_equal(c.steps(), 1000);
  ASSERT_NEAR((*c.start)[0], 0.5, 0.0);
  ASSERT_NEAR((*c.goal)[1], 2.0, 0.0);
  ASSERT_NEAR((*c.start_velocity)[1], 1.0, 0.0);
  expect_error(
      [&] {
        dmpfield::parse_rollout(parse("rollout: {goal_orientation: [1, 0, 0, 0]}")["rollout"], demo,
                                1.0);
      },
      "x.yaml: rollout.goal_orientation: the demonstration has no orientation part to override");
  expect_error(
      [&] {
        dmpfield::parse_rollout(parse("rollout: {dt: 0.1, duration: 0.05}")["rollout"], demo, 1.0);
      },
      "x.yaml: rollout.duration = 0.05: expected a number >= 0.1");
}

void obstacles(void**) {
  const ConfigNode root = parse(
      "obstacles:\n"
      "  - {position: [0, 0]}\n"
      "  - {position: [1, 1], velocity: [-0.1, 0], radius: 0.2, field: static, eta: 2,"
      " influence: 0.4, min_distance: 0.01}\n");
  const std::vector<dmpfield::Obstacle> list = dmpfield::parse_obstacles(root["obstacles"], 2);
  assert_int_equal(list.size(), 2);
  assert_true(list[0].field == dmpfield::FieldType::kDynamic);
  ASSERT_NEAR(list[0].lambda, 10.0, 0.0);
  ASSERT_NEAR(list[0].beta, 2.0, 0.0);
  ASSERT_NEAR(list[0].velocity.norm(), 0.0, 0.0);
  assert_true(list[1].field == dmpfield::FieldType::kStatic);
  ASSERT_NEAR(list[1].velocity[0], -0.1, 0.0);
  ASSERT_NEAR(list[1].radius, 0.2, 0.0);
  ASSERT_NEAR(list[1].eta, 2.0, 0.0);
  ASSERT_NEAR(list[1].influence, 0.4, 0.0);
  ASSERT_NEAR(list[1].min_distance, 0.01, 0.0);
  assert_int_equal(dmpfield::parse_obstacles(parse("obstacles:")["obstacles"], 0).size(), 0);
  assert_int_equal(dmpfield::parse_obstacles(parse("{}")["obstacles"], 2).size(), 0);
  expect_error(
      [] { dmpfield::parse_obstacles(parse("obstacles: [{position: [0, 0]}]")["obstacles"], 7); },
      "x.yaml: obstacles: obstacles act on at most 6 dimensions, the demonstration has 7");
  expect_error(
      [] {
        dmpfield::parse_obstacles(parse("obstacles: [{position: [0], beta: 0.5}]")["obstacles"], 1);
      },
      "x.yaml: obstacles[0].beta = 0.5: expected a number >= 1");
}

void demonstration_sampling(void**) {
  dmpfield::Trajectory demo;
  demo.t = Eigen::Vector3d(1.0, 2.0, 4.0);
  demo.y = Eigen::MatrixXd(3, 2);
  demo.y << 0, 10, 1, 20, 3, 0;
  ASSERT_NEAR(dmpfield::rollout::sample_position(demo, 1.5)[0], 0.5, 1e-15);
  ASSERT_NEAR(dmpfield::rollout::sample_position(demo, 3.0)[1], 10.0, 1e-12);
  ASSERT_NEAR(dmpfield::rollout::sample_position(demo, 2.0)[0], 1.0, 0.0);
  ASSERT_NEAR(dmpfield::rollout::sample_position(demo, 0.0)[1], 10.0, 0.0);  // before: first
  ASSERT_NEAR(dmpfield::rollout::sample_position(demo, 9.0)[0], 3.0, 0.0);   // after: held
  dmpfield::OrientationTrajectory q;
  q.t = Eigen::Vector3d(0.0, 1.0, 2.0);
  const Eigen::Quaterniond z90(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  q.q = {Eigen::Quaterniond::Identity(), z90, z90};
  const Eigen::Quaterniond quarter = dmpfield::rollout::sample_orientation(q, 0.25);
  ASSERT_NEAR(dmpfield::angle_between(quarter, Eigen::Quaterniond::Identity()), M_PI / 8, 1e-12);
  ASSERT_NEAR(dmpfield::angle_between(dmpfield::rollout::sample_orientation(q, 5.0), z90), 0.0,
              1e-12);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(cmocka_unit_test(dmp_defaults_and_values),
                   cmocka_unit_test(min_accel_demo),
                   cmocka_unit_test(min_accel_with_orientation_is_a_pose),
                   cmocka_unit_test(sine_demo),
                   cmocka_unit_test(slerp_demo),
                   cmocka_unit_test(csv_demo),
                   cmocka_unit_test(rollout_defaults_and_overrides),
                   cmocka_unit_test(obstacles),
                   cmocka_unit_test(demonstration_sampling))
// clang-format on
