// SPDX-License-Identifier: BSD-3-Clause
// The shapes of obstacles[] entries (issue 18): `shape: sphere | box | capsule | plane` with the
// keys of that shape only. Each shape parses to the Obstacle it describes (checked through its
// geometry: rotations against hand-written matrices, distances of points placed by hand), every
// key of another shape and every bad value is a ConfigError naming the file, the key, the value
// and what was expected, and dmp-planner and iiwa-sim exit with code 2 and that line.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "dmpfield/config/obstacle_config.hpp"
#include "dmpfield/config/planner_config.hpp"
#include "rollout/rollout_support.hpp"

namespace {

using dmpfield::ConfigNode;
using dmpfield::Obstacle;
using dmpfield::ShapeKind;
using dmpfield::test::expect_error;

constexpr double kPi = 3.14159265358979323846;

const char kDemo[] =
    "demo: {type: min_accel, start: [0.5, 0, 0.5], goal: [0.4, 0.1, 0.5], duration: 2,\n"
    "       start_orientation: [1, 0, 0, 0], goal_orientation: [1, 0, 0, 0]}\n";

// The obstacles of a planner file (3-D, held to planner.obstacle_bounds) listing `entries`.
std::vector<Obstacle> planner_obstacles(const std::string& entries) {
  return dmpfield::parse_planner_config(
             ConfigNode::parse(std::string(kDemo) + "obstacles: [" + entries + "]\n", "x.yaml"))
      .obstacles;
}

Obstacle one(const std::string& entry) {
  const std::vector<Obstacle> list = planner_obstacles(entry);
  assert_int_equal(list.size(), 1);
  return list[0];
}

void expect_matrix_near(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, double tolerance) {
  if (!((a - b).cwiseAbs().maxCoeff() <= tolerance)) {
    std::ostringstream text;
    text << "got\n" << a << "\nexpected\n" << b << "\n";
    std::fprintf(stderr, "%s", text.str().c_str());
    fail();
  }
}

Eigen::Matrix3d rot_x(double a) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}
Eigen::Matrix3d rot_y(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}
Eigen::Matrix3d rot_z(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}

double distance(const Obstacle& o, const Eigen::Vector3d& x) {
  return dmpfield::surface_distance(dmpfield::obstacle_shape(o), x).distance;
}

// Without `shape` an entry is the sphere it always was: today's files read as before.
void sphere_is_the_default(void**) {
  const Obstacle o = one("{position: [0.5, 0.2, 0.4], radius: 0.1}");
  assert_true(o.shape == ShapeKind::kSphere);
  expect_matrix_near(o.rotation, Eigen::Matrix3d::Identity(), 0.0);
  ASSERT_NEAR(o.radius, 0.1, 0.0);
  const Obstacle named = one("{shape: sphere, position: [0.5, 0.2, 0.4], radius: 0.1}");
  assert_true(named.shape == ShapeKind::kSphere);
  ASSERT_NEAR(distance(named, Eigen::Vector3d(0.5, 0.2, 0.7)), 0.2, 1e-12);
}

// A box: half_extents, rpy as R = Rz(yaw) Ry(pitch) Rx(roll) (roll about x first), radius the
// rounding (0 when absent).
void box_is_read(void**) {
  const Obstacle o =
      one("{shape: box, position: [0.6, 0, 0.3], half_extents: [0.2, 0.1, 0.01], "
          "rpy: [0.3, -0.2, 1.1]}");
  assert_true(o.shape == ShapeKind::kBox);
  ASSERT_NEAR(o.half_extents.x(), 0.2, 0.0);
  ASSERT_NEAR(o.half_extents.y(), 0.1, 0.0);
  ASSERT_NEAR(o.half_extents.z(), 0.01, 0.0);
  ASSERT_NEAR(o.radius, 0.0, 0.0);
  expect_matrix_near(o.rotation, rot_z(1.1) * rot_y(-0.2) * rot_x(0.3), 1e-12);
  // A yaw of 90 degrees turns the box's long side (local x) onto the world's y: a point 0.25 m
  // along y from the centre is 0.05 m outside, one 0.15 m along x inside (0.1 - 0.15 below 0).
  const Obstacle turned =
      one("{shape: box, position: [0.6, 0, 0.3], half_extents: [0.2, 0.1, 0.01], "
          "rpy: [0, 0, 1.5707963267948966], radius: 0.005}");
  ASSERT_NEAR(turned.radius, 0.005, 0.0);
  ASSERT_NEAR(distance(turned, Eigen::Vector3d(0.6, 0.25, 0.3)), 0.05 - 0.005, 1e-9);
  assert_true(distance(turned, Eigen::Vector3d(0.75, 0, 0.3)) > 0.0);
  assert_true(distance(turned, Eigen::Vector3d(0.6, 0.15, 0.3)) < 0.0);
  // Without rpy the box is aligned with the world.
  expect_matrix_near(
      one("{shape: box, position: [0.6, 0, 0.3], half_extents: [0.2, 0.1, 0.01]}").rotation,
      Eigen::Matrix3d::Identity(), 0.0);
}

// A capsule: radius (required, > 0), half_length, rpy; its axis is the local z.
void capsule_is_read(void**) {
  const Obstacle o =
      one("{shape: capsule, position: [0.5, 0, 0.5], radius: 0.05, half_length: 0.2, "
          "rpy: [1.5707963267948966, 0, 0]}");
  assert_true(o.shape == ShapeKind::kCapsule);
  ASSERT_NEAR(o.radius, 0.05, 0.0);
  ASSERT_NEAR(o.half_length, 0.2, 0.0);
  expect_matrix_near(o.rotation, rot_x(kPi / 2), 1e-12);
  // Rx(90 deg) turns the local z onto the world's -y: 0.3 m along -y is 0.3 - 0.2 - 0.05 from
  // the surface, 0.3 m along z is 0.3 - 0.05 (beside the segment's middle).
  ASSERT_NEAR(distance(o, Eigen::Vector3d(0.5, -0.3, 0.5)), 0.05, 1e-9);
  ASSERT_NEAR(distance(o, Eigen::Vector3d(0.5, 0, 0.8)), 0.25, 1e-9);
  // Without half_length it is a sphere of the radius, without rpy along the world's z.
  const Obstacle ball = one("{shape: capsule, position: [0.5, 0, 0.5], radius: 0.05}");
  ASSERT_NEAR(ball.half_length, 0.0, 0.0);
  expect_matrix_near(ball.rotation, Eigen::Matrix3d::Identity(), 0.0);
}

// A plane: position a point on it, normal normalised, radius the offset along the normal.
void plane_is_read(void**) {
  const Obstacle o = one("{shape: plane, position: [0, 0, 0], normal: [0, 0, 2]}");
  assert_true(o.shape == ShapeKind::kPlane);
  ASSERT_NEAR((o.normal - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);
  ASSERT_NEAR(o.radius, 0.0, 0.0);
  ASSERT_NEAR(distance(o, Eigen::Vector3d(0.4, -0.3, 0.25)), 0.25, 1e-12);
  const Obstacle wall =
      one("{shape: plane, position: [1, 0, 0], normal: [-1, -1, 0], radius: 0.1}");
  ASSERT_NEAR(wall.normal.norm(), 1.0, 1e-15);
  ASSERT_NEAR(wall.normal.x(), -std::sqrt(0.5), 1e-15);
  // The origin is 1/sqrt(2) in front of the wall through (1, 0, 0), less the offset.
  ASSERT_NEAR(distance(wall, Eigen::Vector3d::Zero()), std::sqrt(0.5) - 0.1, 1e-12);
}

// Shapes in one list with the field keys as before (the field and shape choices are separate).
void shapes_take_the_field_keys(void**) {
  const std::vector<Obstacle> list = planner_obstacles(
      "{shape: box, position: [0.6, 0, 0.3], half_extents: [0.1, 0.1, 0.1], field: static, "
      "eta: 2, influence: 0.3}, "
      "{shape: plane, position: [0, 0, 0], normal: [0, 0, 1], field: steering, gamma: 100}");
  assert_int_equal(list.size(), 2);
  assert_true(list[0].field == dmpfield::FieldType::kStatic);
  ASSERT_NEAR(list[0].eta, 2.0, 0.0);
  assert_true(list[1].field == dmpfield::FieldType::kSteering);
  ASSERT_NEAR(list[1].gamma, 100.0, 0.0);
}

// A key of another shape: the file, the key, its value and the shapes that take it.
void keys_of_another_shape_are_refused(void**) {
  expect_error([] { one("{position: [0.5, 0, 0.5], half_extents: [0.1, 0.1, 0.1]}"); },
               "x.yaml: obstacles[0].half_extents = [0.1, 0.1, 0.1]: expected no half_extents "
               "with shape: sphere (a key of shape: box)");
  expect_error(
      [] {
        one("{shape: box, position: [0.5, 0, 0.5], half_extents: [0.1, 0.1, 0.1], "
            "normal: [0, 0, 1]}");
      },
      "x.yaml: obstacles[0].normal = [0, 0, 1]: expected no normal with shape: box (a key of "
      "shape: plane)");
  expect_error(
      [] {
        one("{shape: box, position: [0.5, 0, 0.5], half_extents: [0.1, 0.1, 0.1], "
            "half_length: 0.2}");
      },
      "x.yaml: obstacles[0].half_length = 0.2: expected no half_length with shape: box (a key of "
      "shape: capsule)");
  expect_error(
      [] { one("{shape: plane, position: [0, 0, 0], normal: [0, 0, 1], rpy: [0, 0, 1]}"); },
      "x.yaml: obstacles[0].rpy = [0, 0, 1]: expected no rpy with shape: plane (a key of shape: "
      "box or capsule)");
  expect_error(
      [] {
        one("{shape: capsule, position: [0.5, 0, 0.5], radius: 0.05, "
            "half_extents: [0.1, 0.1, 0.1]}");
      },
      "x.yaml: obstacles[0].half_extents = [0.1, 0.1, 0.1]: expected no half_extents with shape: "
      "capsule (a key of shape: box)");
  // Keys no shape takes are unknown as before.
  expect_error([] { one("{shape: box, position: [0.5, 0, 0.5], half_extents: [1, 1, 1], q: 1}"); },
               "x.yaml: obstacles[0].q: unknown key (expected one of: position, velocity, radius, "
               "min_distance, field, lambda, beta, shape, half_extents, rpy)");
}

// Bad values of the shape keys: the file, the key, the value and the expectation.
void bad_shape_values_are_refused(void**) {
  expect_error([] { one("{shape: cone, position: [0.5, 0, 0.5]}"); },
               "x.yaml: obstacles[0].shape = cone: expected one of: sphere, box, capsule, plane");
  expect_error([] { one("{shape: box, position: [0.5, 0, 0.5]}"); },
               "x.yaml: obstacles[0].half_extents: missing key (expected a list of 3 numbers, "
               "each > 0)");
  expect_error([] { one("{shape: box, position: [0.5, 0, 0.5], half_extents: [0.1, 0, 0.1]}"); },
               "x.yaml: obstacles[0].half_extents = [0.1, 0, 0.1]: expected a list of 3 numbers, "
               "each > 0");
  expect_error(
      [] { one("{shape: box, position: [0.5, 0, 0.5], half_extents: [1, 1, 1], rpy: [0, 1]}"); },
      "x.yaml: obstacles[0].rpy = [0, 1]: expected a list of 3 numbers");
  expect_error([] { one("{shape: capsule, position: [0.5, 0, 0.5], half_length: 0.1}"); },
               "x.yaml: obstacles[0].radius: missing key (expected a number > 0 (a capsule's "
               "radius))");
  expect_error([] { one("{shape: capsule, position: [0.5, 0, 0.5], radius: 0}"); },
               "x.yaml: obstacles[0].radius = 0: expected a number > 0 (a capsule's radius)");
  expect_error(
      [] { one("{shape: capsule, position: [0.5, 0, 0.5], radius: 0.1, half_length: -1}"); },
      "x.yaml: obstacles[0].half_length = -1: expected a number >= 0");
  expect_error([] { one("{shape: plane, position: [0, 0, 0]}"); },
               "x.yaml: obstacles[0].normal: missing key (expected a list of 3 numbers)");
  expect_error([] { one("{shape: plane, position: [0, 0, 0], normal: [0, 0, 0]}"); },
               "x.yaml: obstacles[0].normal = [0, 0, 0]: expected a nonzero vector (the plane's "
               "outward normal)");
  expect_error([] { one("{shape: plane, position: [0, 0, 0], normal: [0, 0, 1], radius: -1}"); },
               "x.yaml: obstacles[0].radius = -1: expected a number >= 0");
  // Semi-axes make an ellipsoid of a sphere, of no other shape.
  expect_error(
      [] {
        one("{shape: box, position: [0.5, 0, 0.5], half_extents: [1, 1, 1], field: volumetric, "
            "semi_axes: [0.1, 0.1, 0.1]}");
      },
      "x.yaml: obstacles[0].semi_axes = [0.1, 0.1, 0.1]: expected no semi_axes with shape: box "
      "(semi-axes make an ellipsoid of a sphere)");
}

// Shapes need a 3-D position: a box among a 2-D demonstration's obstacles is refused at `shape`.
void shapes_need_a_3d_position(void**) {
  const ConfigNode root = ConfigNode::parse(
      "obstacles: [{shape: box, position: [0.5, 0.5], half_extents: [0.1, 0.1, 0.1]}]\n", "x.yaml");
  expect_error([&root] { dmpfield::parse_obstacles(root["obstacles"], 2); },
               "x.yaml: obstacles[0].shape = box: expected sphere: a box needs a 3-D position (m, "
               "world frame), here 2 entries (obstacles[].position)");
  // A sphere in 2-D reads as before.
  assert_int_equal(
      dmpfield::parse_obstacles(
          ConfigNode::parse("obstacles: [{position: [0.5, 0.5]}]\n", "x.yaml")["obstacles"], 2)
          .size(),
      1);
}

// planner.obstacle_bounds.max_radius holds a box's and a capsule's extent (the sphere about the
// centre that holds them), a plane's offset, and a plane's point lies in the workspace box.
void shapes_are_held_to_the_bounds(void**) {
  // |[0.6, 0.6, 0.6]| = 1.04 > 1; [0.5, 0.5, 0.5]: 0.87 passes.
  expect_error(
      [] { one("{shape: box, position: [0.5, 0, 0.5], half_extents: [0.6, 0.6, 0.6]}"); },
      "x.yaml: obstacles[0].half_extents = [0.6, 0.6, 0.6]: expected a box within 1 m of its "
      "centre (|half_extents| + radius = 1.03923 m; planner.obstacle_bounds.max_radius)");
  assert_true(one("{shape: box, position: [0.5, 0, 0.5], half_extents: [0.5, 0.5, 0.5]}").shape ==
              ShapeKind::kBox);
  expect_error(
      [] { one("{shape: capsule, position: [0.5, 0, 0.5], radius: 0.1, half_length: 0.95}"); },
      "x.yaml: obstacles[0].half_length = 0.95: expected a capsule within 1 m of its centre "
      "(half_length + radius = 1.05 m; planner.obstacle_bounds.max_radius)");
  expect_error([] { one("{shape: plane, position: [0, 0, 0], normal: [0, 0, 1], radius: 1.5}"); },
               "x.yaml: obstacles[0].radius = 1.5: expected a radius of at most 1 m "
               "(planner.obstacle_bounds.max_radius)");
  expect_error([] { one("{shape: plane, position: [0, 0, -2], normal: [0, 0, 1]}"); },
               "x.yaml: obstacles[0].position = [0, 0, -2]: expected a centre inside the "
               "workspace box [-3, 3] x [-3, 3] x [-1, 3] m (planner.obstacle_bounds."
               "workspace_min, workspace_max)");
}

// The programs exit with code 2 and the one line for a key of another shape: dmp-planner for its
// --config, iiwa-sim for its --obstacles (the same obstacles list).
void programs_exit_2_for_a_key_of_another_shape(void**) {
  const dmpfield::test::ScratchDir scratch;
  const std::string config = scratch.write(
      "p.yaml", std::string(kDemo) +
                    "obstacles:\n  - {shape: box, position: [0.5, 0, 0.5], half_extents: [0.1, "
                    "0.1, 0.1], normal: [0, 0, 1]}\n");
  const std::string line =
      ": obstacles[0].normal = [0, 0, 1]: expected no normal with shape: box (a key of shape: "
      "plane)";
  const dmpfield::test::Run planner = dmpfield::test::run_program(
      scratch, dmpfield::test::environment("DMPFIELD_BIN") + "/dmp-planner",
      {"--config", config, "--lcm-url", "memq://"});
  if (planner.code != 2) std::fprintf(stderr, "stderr: %s", planner.err.c_str());
  assert_int_equal(planner.code, 2);
  ASSERT_CONTAINS(dmpfield::test::last_line(planner.err), "dmp-planner: " + config + line);
  const dmpfield::test::Run sim = dmpfield::test::run_program(
      scratch, dmpfield::test::environment("DMPFIELD_BIN") + "/iiwa-sim",
      {"--config", dmpfield::test::repo_path("config/sim.yaml"), "--obstacles", config, "--lcm-url",
       "memq://"});
  if (sim.code != 2) std::fprintf(stderr, "stderr: %s", sim.err.c_str());
  assert_int_equal(sim.code, 2);
  ASSERT_CONTAINS(dmpfield::test::last_line(sim.err), config + line);
}

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(sphere_is_the_default), cmocka_unit_test(box_is_read),
                   cmocka_unit_test(capsule_is_read), cmocka_unit_test(plane_is_read),
                   cmocka_unit_test(shapes_take_the_field_keys),
                   cmocka_unit_test(keys_of_another_shape_are_refused),
                   cmocka_unit_test(bad_shape_values_are_refused),
                   cmocka_unit_test(shapes_need_a_3d_position),
                   cmocka_unit_test(shapes_are_held_to_the_bounds),
                   cmocka_unit_test(programs_exit_2_for_a_key_of_another_shape))
