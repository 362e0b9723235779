// SPDX-License-Identifier: BSD-3-Clause
// obstacle-send: its options into an obstacle_t, every shape's options (issue 18), motion with
// elapsed time, and the process's exit codes (2 for bad flags; the successful runs publish to the
// in-process memq:// provider, or to an LCM log file through LCM's file:// provider, which the
// test decodes as a receiver does).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/channels.hpp"
#include "common/obstacle_messages.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"
#include "obstacle_send/obstacle_sender.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::obstacle_t;
using dmpfield::nodes::ObstacleSendOptions;

ObstacleSendOptions parse(std::vector<const char*> args) {
  args.insert(args.begin(), "obstacle-send");
  const dmpfield::nodes::CommandLine line(static_cast<int>(args.size()), args.data(),
                                          dmpfield::nodes::obstacle_send_options(),
                                          dmpfield::nodes::obstacle_send_switches());
  return dmpfield::nodes::parse_obstacle_send(line);
}

void full_options(void**) {
  const ObstacleSendOptions options =
      parse({"--id",        "7",   "--position", "0.5,-0.2,1", "--velocity", "0,0.1,0",
             "--radius",    "0.2", "--field",    "static",     "--eta",      "2",
             "--influence", "0.3", "--lifetime", "1.5",        "--rate",     "50",
             "--duration",  "2",   "--lcm-url",  "memq://"});
  const obstacle_t& o = options.obstacle;
  assert_int_equal(o.id, 7);
  assert_int_equal(o.action, obstacle_t::ADD_OR_UPDATE);
  ASSERT_NEAR(o.position[1], -0.2, 0.0);
  ASSERT_NEAR(o.velocity[1], 0.1, 0.0);
  ASSERT_NEAR(o.radius, 0.2, 0.0);
  assert_int_equal(o.field, obstacle_t::FIELD_STATIC);
  ASSERT_NEAR(o.eta, 2.0, 0.0);
  ASSERT_NEAR(o.influence, 0.3, 0.0);
  assert_true(std::isnan(o.lambda_));
  assert_true(std::isnan(o.beta));
  ASSERT_NEAR(o.lifetime, 1.5, 0.0);
  ASSERT_NEAR(options.rate, 50.0, 0.0);
  ASSERT_NEAR(options.duration, 2.0, 0.0);
  assert_string_equal(options.lcm_url.c_str(), "memq://");
}

void defaults_and_removal(void**) {
  ObstacleSendOptions options = parse({"--id", "1", "--position", "0,0,1"});
  ASSERT_NEAR(options.obstacle.radius, 0.05, 0.0);
  assert_int_equal(options.obstacle.field, obstacle_t::FIELD_DEFAULT);
  ASSERT_NEAR(options.obstacle.lifetime, 0.0, 0.0);
  ASSERT_NEAR(options.rate, 0.0, 0.0);
  options = parse({"--id", "3", "--remove"});
  assert_int_equal(options.obstacle.action, obstacle_t::REMOVE);
  assert_int_equal(options.obstacle.id, 3);
  options = parse({"--remove-all"});
  assert_int_equal(options.obstacle.action, obstacle_t::REMOVE_ALL);
}

// --field names every method (the code of obstacle_t.field), --semi-axes an ellipsoid.
void every_field_and_semi_axes(void**) {
  const struct {
    const char* name;
    int code;
  } fields[] = {{"dynamic", obstacle_t::FIELD_DYNAMIC},
                {"static", obstacle_t::FIELD_STATIC},
                {"steering", obstacle_t::FIELD_STEERING},
                {"volumetric", obstacle_t::FIELD_VOLUMETRIC},
                {"modulation", obstacle_t::FIELD_MODULATION}};
  for (const auto& f : fields) {
    const ObstacleSendOptions options =
        parse({"--id", "1", "--position", "0,0,1", "--field", f.name});
    assert_int_equal(options.obstacle.field, f.code);
    for (const double a : options.obstacle.semi_axes) ASSERT_NEAR(a, 0.0, 0.0);
  }
  const ObstacleSendOptions ellipsoid = parse(
      {"--id", "1", "--position", "0,0,1", "--field", "volumetric", "--semi-axes", "0.1,0.2,0.3"});
  ASSERT_NEAR(ellipsoid.obstacle.semi_axes[0], 0.1, 0.0);
  ASSERT_NEAR(ellipsoid.obstacle.semi_axes[2], 0.3, 0.0);
}

void position_moves_with_elapsed_time(void**) {
  const ObstacleSendOptions options =
      parse({"--id", "1", "--position", "1,2,3", "--velocity", "0.5,0,-1"});
  const obstacle_t moved = dmpfield::nodes::obstacle_at(options.obstacle, 2.0);
  ASSERT_NEAR(moved.position[0], 2.0, 1e-15);
  ASSERT_NEAR(moved.position[1], 2.0, 0.0);
  ASSERT_NEAR(moved.position[2], 1.0, 1e-15);
  ASSERT_NEAR(moved.velocity[2], -1.0, 0.0);
}

void bad_options_throw(void**) {
  const std::vector<std::vector<const char*>> bad = {
      {"--position", "0,0,1"},
      {"--id", "1"},
      {"--id", "x", "--position", "0,0,1"},
      {"--id", "1", "--position", "0,0"},
      {"--id", "1", "--position", "0,0,1", "--radius", "-1"},
      {"--id", "1", "--position", "0,0,1", "--field", "magnetic"},
      {"--id", "1", "--position", "0,0,1", "--beta", "0.5"},
      {"--id", "1", "--position", "0,0,1", "--rate", "10"},
      {"--id", "1", "--position", "0,0,1", "--rate", "0", "--duration", "1"},
      {"--id", "1", "--remove", "--remove-all"},
      {"--id", "1", "--position", "0,0,1", "--semi-axes", "0.1,0.2,0.3"},
      {"--id", "1", "--position", "0,0,1", "--field", "static", "--semi-axes", "0.1,0.2,0.3"},
      {"--id", "1", "--position", "0,0,1", "--field", "volumetric", "--semi-axes", "0.1,0,0.3"},
      {"--id", "1", "--position", "0,0,1", "--field", "volumetric", "--semi-axes", "0.1,0.2"},
  };
  for (const std::vector<const char*>& args : bad) {
    bool threw = false;
    try {
      parse(args);
    } catch (const std::invalid_argument&) {
      threw = true;
    }
    if (!threw) {
      std::fprintf(stderr, "accepted: %s %s\n", args[0], args.size() > 1 ? args[1] : "");
      fail();
    }
  }
}

// The one OBSTACLES message a run of obstacle-send with args publishes, decoded from the LCM log
// it writes (file:// provider) through the receivers' receive_obstacles.
dmpfield::obstacles_t sent_by_the_process(std::vector<std::string> args) {
  char path[] = "/tmp/dmpfield_obstacle_send_XXXXXX.lcmlog";
  const int fd = mkstemps(path, 7);
  assert_true(fd >= 0);
  close(fd);
  args.push_back("--lcm-url");
  args.push_back(std::string("file://") + path + "?mode=w");
  const dmpfield::test::Run run = dmpfield::test::run_to_exit("obstacle-send", args);
  if (run.exit_code != 0) std::fprintf(stderr, "%s\n", run.error_output.c_str());
  assert_int_equal(run.exit_code, 0);
  dmpfield::obstacles_t message{};
  {
    lcm::LogFile log(path, "r");
    assert_true(log.good());
    const lcm::LogEvent* event = log.readNextEvent();
    assert_non_null(event);
    assert_string_equal(event->channel.c_str(), dmpfield::nodes::kObstaclesChannel);
    assert_true(dmpfield::nodes::receive_obstacles(event->data, event->datalen, message).ok());
    assert_null(log.readNextEvent());
  }
  unlink(path);
  assert_int_equal(message.num_obstacles, 1);
  assert_true(dmpfield::nodes::check_obstacle(message.obstacles[0]).ok());
  return message;
}

// Each shape's options, through the real process and back: the entry decodes, passes the
// receivers' checks and becomes the solid that was asked for.
void every_shape_round_trips(void**) {
  using dmpfield::ShapeKind;
  const dmpfield::Obstacle defaults;
  // A sphere, as before shapes: every shape field 0.
  obstacle_t o =
      sent_by_the_process({"--id", "1", "--position", "0.5,0,0.4", "--radius", "0.1"}).obstacles[0];
  assert_int_equal(o.shape, obstacle_t::SHAPE_SPHERE);
  ASSERT_NEAR(o.radius, 0.1, 0.0);
  for (const double q : o.orientation) ASSERT_NEAR(q, 0.0, 0.0);
  for (int i = 0; i < 3; ++i) {
    ASSERT_NEAR(o.half_extents[i], 0.0, 0.0);
    ASSERT_NEAR(o.normal[i], 0.0, 0.0);
  }

  // A box turned 90 degrees about z: its local x along the world's y.
  o = sent_by_the_process({"--id", "2", "--position", "0.6,0.1,0.3", "--shape", "box",
                           "--half-extents", "0.1,0.2,0.05", "--rpy", "0,0,1.5707963267948966"})
          .obstacles[0];
  assert_int_equal(o.shape, obstacle_t::SHAPE_BOX);
  ASSERT_NEAR(o.half_extents[1], 0.2, 0.0);
  ASSERT_NEAR(o.radius, 0.0, 0.0);  // a box's rounding defaults to 0
  dmpfield::Obstacle solid = dmpfield::nodes::obstacle_from_entry(o, defaults, 0.0);
  assert_true(solid.shape == ShapeKind::kBox && solid.is_valid());
  assert_true((solid.rotation * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm() <
              1e-12);
  // Inside the box, 0.15 m along the world's x is 0.05 m inside its 0.2 m half-extent.
  const dmpfield::SurfaceDistance inside = dmpfield::surface_distance(
      dmpfield::obstacle_shape(solid), Eigen::Vector3d(0.6 + 0.15, 0.1, 0.3));
  ASSERT_NEAR(inside.distance, -0.05, 1e-12);

  // A capsule tilted about x by roll: its axis (local z) in the world's y-z plane.
  const double roll = 0.3;
  o = sent_by_the_process({"--id", "3", "--position", "0.4,-0.3,0.5", "--velocity", "0,0.2,0",
                           "--shape", "capsule", "--radius", "0.04", "--half-length", "0.15",
                           "--rpy", "0.3,0,0"})
          .obstacles[0];
  assert_int_equal(o.shape, obstacle_t::SHAPE_CAPSULE);
  ASSERT_NEAR(o.half_length, 0.15, 0.0);
  ASSERT_NEAR(o.radius, 0.04, 0.0);
  ASSERT_NEAR(o.velocity[1], 0.2, 0.0);
  solid = dmpfield::nodes::obstacle_from_entry(o, defaults, 0.0);
  assert_true(solid.shape == ShapeKind::kCapsule && solid.is_valid());
  const Eigen::Vector3d axis = solid.rotation * Eigen::Vector3d::UnitZ();
  assert_true((axis - Eigen::Vector3d(0.0, -std::sin(roll), std::cos(roll))).norm() < 1e-12);

  // A plane: the normal is normalised.
  o = sent_by_the_process(
          {"--id", "4", "--position", "0,0,0.1", "--shape", "plane", "--normal", "0,3,4"})
          .obstacles[0];
  assert_int_equal(o.shape, obstacle_t::SHAPE_PLANE);
  ASSERT_NEAR(o.normal[1], 0.6, 1e-15);
  ASSERT_NEAR(o.normal[2], 0.8, 1e-15);
  for (const double q : o.orientation) ASSERT_NEAR(q, 0.0, 0.0);
  solid = dmpfield::nodes::obstacle_from_entry(o, defaults, 0.0);
  assert_true(solid.shape == ShapeKind::kPlane && solid.is_valid());
  ASSERT_NEAR(
      dmpfield::surface_distance(dmpfield::obstacle_shape(solid), Eigen::Vector3d(0.0, 0.6, 0.9))
          .distance,
      1.0, 1e-12);
}

// quaternion_of_rpy is URDF's fixed-axes rotation Rz(y) Ry(p) Rx(r), a unit quaternion.
void rpy_is_fixed_axes_xyz(void**) {
  const double r = 0.4, p = -0.7, y = 2.1;
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  const Eigen::Quaterniond q = dmpfield::nodes::quaternion_of_rpy(r, p, y);
  ASSERT_NEAR(q.norm(), 1.0, 1e-15);
  assert_true((q.toRotationMatrix() - expected).cwiseAbs().maxCoeff() < 1e-12);
  // Pitch alone turns the local x towards -z (a right-handed turn about y).
  const Eigen::Vector3d x =
      dmpfield::nodes::quaternion_of_rpy(0, 0.5, 0) * Eigen::Vector3d::UnitX();
  ASSERT_NEAR(x.z(), -std::sin(0.5), 1e-15);
}

// Bad shape options: each throws (exit code 2 in the process) naming the option.
void bad_shape_options_throw(void**) {
  const struct {
    std::vector<const char*> args;
    const char* named;
  } bad[] = {
      {{"--shape", "cone"}, "--shape"},
      {{"--shape", "box"}, "--half-extents"},
      {{"--shape", "box", "--half-extents", "0.1,0,0.1"}, "--half-extents"},
      {{"--shape", "box", "--half-extents", "0.1,-1,0.1"}, "--half-extents"},
      {{"--shape", "box", "--half-extents", "0.1,0.1"}, "--half-extents"},
      {{"--shape", "box", "--half-extents", "0.1,0.1,0.1", "--rpy", "0,nan,0"}, "--rpy"},
      {{"--shape", "box", "--half-extents", "0.1,0.1,0.1", "--normal", "0,0,1"}, "--normal"},
      {{"--shape", "box", "--half-extents", "0.1,0.1,0.1", "--half-length", "1"}, "--half-length"},
      {{"--shape", "capsule"}, "--half-length"},
      {{"--shape", "capsule", "--half-length", "-0.1"}, "--half-length"},
      {{"--shape", "capsule", "--half-length", "0.1", "--radius", "0"}, "--radius"},
      {{"--shape", "capsule", "--half-length", "0.1", "--half-extents", "1,1,1"}, "--half-extents"},
      {{"--shape", "plane"}, "--normal"},
      {{"--shape", "plane", "--normal", "0,0,0"}, "--normal"},
      {{"--shape", "plane", "--normal", "0,0,1", "--rpy", "0,0,1"}, "--rpy"},
      {{"--shape", "plane", "--normal", "0,0,1", "--radius", "-0.1"}, "--radius"},
      {{"--rpy", "0,0,1"}, "--rpy"},
      {{"--half-extents", "0.1,0.1,0.1"}, "--half-extents"},
      {{"--normal", "0,0,1"}, "--normal"},
      {{"--half-length", "0.1"}, "--half-length"},
      {{"--shape", "box", "--half-extents", "0.1,0.1,0.1", "--field", "volumetric", "--semi-axes",
        "0.1,0.2,0.3"},
       "--semi-axes"},
  };
  for (const auto& b : bad) {
    std::vector<const char*> args = {"--id", "1", "--position", "0.5,0,0.5"};
    args.insert(args.end(), b.args.begin(), b.args.end());
    std::string error;
    try {
      parse(args);
    } catch (const std::invalid_argument& e) {
      error = e.what();
    }
    if (error.find(b.named) == std::string::npos) {
      std::fprintf(stderr, "%s %s: error '%s', expected one naming %s\n", b.args[0],
                   b.args.size() > 1 ? b.args[1] : "", error.c_str(), b.named);
      fail();
    }
  }
  // The process: exit code 2, the option named on stderr.
  const dmpfield::test::Run run = dmpfield::test::run_to_exit(
      "obstacle-send",
      {"--id", "1", "--position", "0,0,1", "--shape", "box", "--half-extents", "0.1,0,0.1"});
  assert_int_equal(run.exit_code, 2);
  assert_true(run.error_output.find("--half-extents '0.1,0,0.1'") != std::string::npos);
}

void process_exit_codes(void**) {
  dmpfield::test::Run run = dmpfield::test::run_to_exit("obstacle-send", {"--id", "1"});
  assert_int_equal(run.exit_code, 2);
  assert_true(run.error_output.find("--position") != std::string::npos);
  run = dmpfield::test::run_to_exit("obstacle-send", {"--wat"});
  assert_int_equal(run.exit_code, 2);
  run = dmpfield::test::run_to_exit(
      "obstacle-send", {"--id", "1", "--position", "0,0,1", "--rate", "100", "--duration", "0.05",
                        "--lcm-url", "memq://"});
  assert_int_equal(run.exit_code, 0);
  assert_string_equal(run.error_output.c_str(), "");
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(full_options),
    cmocka_unit_test(defaults_and_removal),
    cmocka_unit_test(every_field_and_semi_axes),
    cmocka_unit_test(position_moves_with_elapsed_time),
    cmocka_unit_test(bad_options_throw),
    cmocka_unit_test(every_shape_round_trips),
    cmocka_unit_test(rpy_is_fixed_axes_xyz),
    cmocka_unit_test(bad_shape_options_throw),
    cmocka_unit_test(process_exit_codes))
// clang-format on
