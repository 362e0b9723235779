// SPDX-License-Identifier: BSD-3-Clause
// Writes the seed inputs of fuzz_messages (one valid message of each type, prefixed by its type
// byte) into the folder given: `fuzz_make_seeds tests/fuzz/corpus/messages`. The committed seeds
// were made with it; rerun it after a message definition changes (the fingerprint of a changed
// type changes, and a seed of the old one no longer decodes). OBSTACLES has three: spheres,
// every shape, and an entry for each bad shape field.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "dmpfield/iiwa_command_t.hpp"
#include "dmpfield/iiwa_status_t.hpp"
#include "dmpfield/obstacles_t.hpp"
#include "dmpfield/planner_goal_t.hpp"
#include "dmpfield/planner_state_t.hpp"
#include "drake/lcmt_iiwa_command.hpp"
#include "drake/lcmt_iiwa_status.hpp"
#include "iiwa_start.hpp"

namespace {

template <class Message>
void write(const std::string& path, std::uint8_t kind, const Message& message) {
  std::vector<std::uint8_t> bytes(1 + message.getEncodedSize());
  bytes[0] = kind;
  message.encode(bytes.data() + 1, 0, static_cast<int>(bytes.size() - 1));
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds FOLDER\n");
    return 2;
  }
  const std::string dir = argv[1];
  using namespace dmpfield;
  const std::vector<double> q(test::kIiwaStartQ.begin(), test::kIiwaStartQ.end());
  iiwa_status_t status{};
  status.utime = 1000;
  status.num_joints = 7;
  status.joint_position_measured = q;
  status.joint_velocity_estimated.assign(7, 0.0);
  status.joint_velocity_commanded.assign(7, 0.0);
  status.joint_torque_measured.assign(7, 0.0);
  status.sender_id = 1;  // one sender, its first message (common/sender.hpp)
  status.sequence = 1;
  write(dir + "/status", 0, status);
  iiwa_command_t command{};
  command.num_joints = 7;
  command.joint_velocity.assign(7, 0.1);
  command.status_utime = 1000;
  command.sender_id = 1;
  command.sequence = 1;
  write(dir + "/command", 1, command);
  obstacles_t obstacles{};
  obstacles.num_obstacles = 3;
  obstacles.obstacles.resize(3);
  obstacles.obstacles[0].id = 1;
  obstacles.obstacles[0].position[0] = 0.3;
  obstacles.obstacles[0].position[2] = 0.9;
  obstacles.obstacles[0].velocity[1] = 0.1;
  obstacles.obstacles[0].radius = 0.05;
  obstacles.obstacles[0].lifetime = 1.0;
  obstacles.obstacles[1].id = 1;
  obstacles.obstacles[1].action = obstacle_t::REMOVE;
  // An ellipsoid with the volumetric field (obstacle_t.semi_axes).
  obstacles.obstacles[2].id = 2;
  obstacles.obstacles[2].position[0] = -0.3;
  obstacles.obstacles[2].position[2] = 0.8;
  obstacles.obstacles[2].radius = 0.05;
  obstacles.obstacles[2].field = obstacle_t::FIELD_VOLUMETRIC;
  obstacles.obstacles[2].semi_axes[0] = 0.05;
  obstacles.obstacles[2].semi_axes[1] = 0.1;
  obstacles.obstacles[2].semi_axes[2] = 0.08;
  obstacles.sender_id = 1;
  obstacles.sequence = 1;
  write(dir + "/obstacles", 2, obstacles);
  // Every shape (issue 18): a box turned about z, a capsule, the table's plane and a sphere.
  obstacles_t shapes{};
  shapes.num_obstacles = 4;
  shapes.obstacles.resize(4);
  obstacle_t& box = shapes.obstacles[0];
  box.id = 3;
  box.shape = obstacle_t::SHAPE_BOX;
  box.position[0] = 0.6;
  box.position[2] = 0.3;
  box.half_extents[0] = 0.1;
  box.half_extents[1] = 0.2;
  box.half_extents[2] = 0.3;
  box.orientation[0] = 0.9800665778412416;  // cos(0.2), sin(0.2): 0.4 rad about z
  box.orientation[3] = 0.19866933079506122;
  obstacle_t& capsule = shapes.obstacles[1];
  capsule.id = 4;
  capsule.shape = obstacle_t::SHAPE_CAPSULE;
  capsule.position[1] = 0.6;
  capsule.position[2] = 0.5;
  capsule.velocity[0] = 0.2;
  capsule.radius = 0.05;
  capsule.half_length = 0.2;
  capsule.orientation[0] = 1.0;
  capsule.field = obstacle_t::FIELD_MODULATION;
  obstacle_t& plane = shapes.obstacles[2];
  plane.id = 5;
  plane.shape = obstacle_t::SHAPE_PLANE;
  plane.normal[2] = 1.0;
  plane.lifetime = 2.0;
  obstacle_t& sphere = shapes.obstacles[3];
  sphere.id = 6;
  sphere.position[0] = -0.4;
  sphere.position[2] = 0.9;
  sphere.radius = 0.05;
  shapes.sender_id = 1;
  shapes.sequence = 2;
  write(dir + "/obstacles_shapes", 2, shapes);
  // Bad shape fields, each refused by check_obstacle: an unknown shape code, a capsule of radius
  // 0, a plane's normal off unit, a flat box, a quaternion off unit, a plane with an orientation,
  // a box with a normal, a sphere with half-extents, a volumetric box with semi-axes.
  obstacles_t bad = shapes;
  bad.num_obstacles = 9;
  bad.obstacles.resize(9);
  for (int i = 0; i < 9; ++i) {
    bad.obstacles[i] = shapes.obstacles[i % 3];  // box, capsule, plane, box, ...
    bad.obstacles[i].id = 10 + i;
  }
  bad.obstacles[0].shape = 7;
  bad.obstacles[1].radius = 0.0;
  bad.obstacles[2].normal[2] = 0.5;
  bad.obstacles[3].half_extents[1] = 0.0;
  bad.obstacles[4].orientation[0] = 0.9;
  bad.obstacles[5].orientation[0] = 1.0;
  bad.obstacles[6].normal[0] = 1.0;
  bad.obstacles[7] = sphere;
  bad.obstacles[7].id = 17;
  bad.obstacles[7].half_extents[0] = 0.1;
  bad.obstacles[8] = box;
  bad.obstacles[8].id = 18;
  bad.obstacles[8].field = obstacle_t::FIELD_VOLUMETRIC;
  for (double& a : bad.obstacles[8].semi_axes) a = 0.1;
  bad.sequence = 3;
  write(dir + "/obstacles_bad_shapes", 2, bad);
  planner_goal_t goal{};
  goal.position[0] = -0.2;
  goal.position[1] = 0.4;
  goal.position[2] = 1.0;
  goal.orientation[0] = 1.0;
  goal.has_orientation = true;
  goal.sender_id = 1;
  goal.sequence = 1;
  write(dir + "/goal", 3, goal);
  ::drake::lcmt_iiwa_status drake_status{};
  drake_status.utime = 5000;
  drake_status.num_joints = 7;
  for (auto* joints : {&drake_status.joint_position_measured,
                       &drake_status.joint_position_commanded, &drake_status.joint_position_ipo}) {
    *joints = q;
  }
  for (auto* joints : {&drake_status.joint_velocity_estimated, &drake_status.joint_torque_measured,
                       &drake_status.joint_torque_commanded, &drake_status.joint_torque_external}) {
    joints->assign(7, 0.0);
  }
  write(dir + "/drake_status", 4, drake_status);
  ::drake::lcmt_iiwa_command drake_command{};
  drake_command.utime = 5000;
  drake_command.num_joints = 7;
  drake_command.joint_position = q;
  write(dir + "/drake_command", 5, drake_command);
  planner_state_t state{};
  state.state = planner_state_t::RUNNING;
  state.fault = "";
  state.phase_slowdown = 1.0;
  write(dir + "/planner_state", 6, state);
  return 0;
}
