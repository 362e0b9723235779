// SPDX-License-Identifier: BSD-3-Clause
// Message validation of the nodes (src/nodes/common/message_checks.hpp) and bounded decoding:
// every field a check covers is broken once, and the reason names it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "common/bounded_decode.hpp"
#include "common/message_checks.hpp"
#include "common/obstacle_messages.hpp"
#include "common/planner_state_codes.hpp"
#include "dmpfield/planner_state_t.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::iiwa_command_t;
using dmpfield::iiwa_status_t;
using dmpfield::obstacle_t;
using dmpfield::obstacles_t;
using dmpfield::planner_goal_t;
using dmpfield::nodes::MessageCheck;
using dmpfield::nodes::MessageFault;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

void expect_fault(const MessageCheck& check, MessageFault fault, const std::string& field,
                  int index) {
  const std::string text = dmpfield::nodes::describe(check);
  if (check.fault != fault || field != check.field || check.index != index) {
    std::fprintf(stderr, "unexpected check result: %s (field %s, index %d)\n", text.c_str(),
                 check.field, check.index);
    fail();
  }
  assert_true(text.find(field) != std::string::npos);
}

iiwa_command_t valid_command() {
  iiwa_command_t msg{};
  msg.num_joints = 7;
  msg.joint_velocity.assign(7, 0.1);
  return msg;
}

obstacle_t valid_obstacle() {
  obstacle_t o{};
  o.id = 4;
  o.action = obstacle_t::ADD_OR_UPDATE;
  o.position[0] = 0.5;
  o.radius = 0.1;
  o.field = obstacle_t::FIELD_DYNAMIC;
  o.lambda_ = kNaN;
  o.beta = -1.0;
  o.eta = 0.0;
  o.influence = -kInf;
  return o;
}

void command_valid_passes(void**) {
  const MessageCheck check = dmpfield::nodes::check_iiwa_command(valid_command(), 7);
  assert_true(check.ok());
  assert_string_equal(dmpfield::nodes::describe(check).c_str(), "ok");
}

void command_wrong_num_joints(void**) {
  iiwa_command_t msg = valid_command();
  msg.num_joints = 6;
  msg.joint_velocity.resize(6);
  const MessageCheck check = dmpfield::nodes::check_iiwa_command(msg, 7);
  expect_fault(check, MessageFault::kCountMismatch, "num_joints", -1);
  ASSERT_NEAR(check.value, 6.0, 0.0);
  ASSERT_NEAR(check.bound, 7.0, 0.0);
  assert_true(dmpfield::nodes::describe(check).find("num_joints = 6, expected 7") !=
              std::string::npos);
}

void command_array_size_mismatch(void**) {
  iiwa_command_t msg = valid_command();
  msg.joint_velocity.resize(5);
  expect_fault(dmpfield::nodes::check_iiwa_command(msg, 7), MessageFault::kSizeMismatch,
               "joint_velocity", -1);
}

void command_nan_and_inf(void**) {
  for (const double bad : {kNaN, kInf, -kInf}) {
    iiwa_command_t msg = valid_command();
    msg.joint_velocity[3] = bad;
    expect_fault(dmpfield::nodes::check_iiwa_command(msg, 7), MessageFault::kNonFinite,
                 "joint_velocity", 3);
  }
}

void status_checks_every_array(void**) {
  iiwa_status_t msg{};
  msg.num_joints = 2;
  msg.joint_position_measured = {0.0, 0.0};
  msg.joint_velocity_estimated = {0.0, 0.0};
  msg.joint_velocity_commanded = {0.0, 0.0};
  msg.joint_torque_measured = {0.0, 0.0};
  assert_true(dmpfield::nodes::check_iiwa_status(msg, 2).ok());
  expect_fault(dmpfield::nodes::check_iiwa_status(msg, 3), MessageFault::kCountMismatch,
               "num_joints", -1);
  std::vector<double> iiwa_status_t::*arrays[] = {
      &iiwa_status_t::joint_position_measured, &iiwa_status_t::joint_velocity_estimated,
      &iiwa_status_t::joint_velocity_commanded, &iiwa_status_t::joint_torque_measured};
  const char* names[] = {"joint_position_measured", "joint_velocity_estimated",
                         "joint_velocity_commanded", "joint_torque_measured"};
  for (int a = 0; a < 4; ++a) {
    iiwa_status_t broken = msg;
    (broken.*arrays[a])[1] = kNaN;
    expect_fault(dmpfield::nodes::check_iiwa_status(broken, 2), MessageFault::kNonFinite, names[a],
                 1);
  }
}

void obstacles_framing(void**) {
  obstacles_t msg{};
  msg.num_obstacles = 2;
  msg.obstacles.resize(2);
  assert_true(dmpfield::nodes::check_obstacles(msg).ok());
  msg.obstacles.resize(1);
  expect_fault(dmpfield::nodes::check_obstacles(msg), MessageFault::kSizeMismatch, "obstacles", -1);
  msg.num_obstacles = -1;
  msg.obstacles.clear();
  expect_fault(dmpfield::nodes::check_obstacles(msg), MessageFault::kSizeMismatch, "obstacles", -1);
}

void obstacle_valid_with_default_gains(void**) {
  assert_true(dmpfield::nodes::check_obstacle(valid_obstacle()).ok());
}

void obstacle_bad_fields(void**) {
  obstacle_t o = valid_obstacle();
  o.position[1] = kNaN;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNonFinite, "position", 1);
  o = valid_obstacle();
  o.velocity[2] = kInf;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNonFinite, "velocity", 2);
  o = valid_obstacle();
  o.radius = -0.01;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNegative, "radius", -1);
  o = valid_obstacle();
  o.radius = kNaN;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNonFinite, "radius", -1);
  o = valid_obstacle();
  o.lifetime = -1.0;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNegative, "lifetime", -1);
  o = valid_obstacle();
  o.action = 3;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kBadEnum, "action", -1);
  o = valid_obstacle();
  o.action = -1;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kBadEnum, "action", -1);
  o = valid_obstacle();
  o.field = 7;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kBadEnum, "field", -1);
  o = valid_obstacle();
  o.eta = kInf;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kInfiniteGain, "eta", -1);
  o = valid_obstacle();
  o.lambda_ = kInf;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kInfiniteGain, "lambda_", -1);
}

// obstacle_t.field codes 0-5 and semi_axes (issue 17): every code is accepted and becomes its
// method; an unknown code or bad semi-axes are refused with the reason, counted and never applied.
void obstacle_fields_and_semi_axes(void**) {
  using dmpfield::FieldType;
  for (int code = obstacle_t::FIELD_DEFAULT; code <= obstacle_t::FIELD_MODULATION; ++code) {
    obstacle_t o = valid_obstacle();
    o.field = static_cast<std::int8_t>(code);
    assert_true(dmpfield::nodes::check_obstacle(o).ok());
  }
  const struct {
    int code;
    FieldType type;
  } methods[] = {{obstacle_t::FIELD_DYNAMIC, FieldType::kDynamic},
                 {obstacle_t::FIELD_STATIC, FieldType::kStatic},
                 {obstacle_t::FIELD_STEERING, FieldType::kSteering},
                 {obstacle_t::FIELD_VOLUMETRIC, FieldType::kVolumetric},
                 {obstacle_t::FIELD_MODULATION, FieldType::kModulation}};
  dmpfield::Obstacle defaults;
  defaults.field = FieldType::kStatic;
  for (const auto& m : methods) {
    obstacle_t o = valid_obstacle();
    o.field = static_cast<std::int8_t>(m.code);
    const dmpfield::Obstacle obstacle = dmpfield::nodes::obstacle_from_entry(o, defaults, 0.0);
    assert_true(obstacle.field == m.type);
    assert_true(obstacle.is_valid());
    assert_int_equal(dmpfield::nodes::code_of_field(m.type), m.code);
  }
  obstacle_t o = valid_obstacle();
  o.field = obstacle_t::FIELD_DEFAULT;
  assert_true(dmpfield::nodes::obstacle_from_entry(o, defaults, 0.0).field == FieldType::kStatic);
  o.field = obstacle_t::FIELD_MODULATION + 1;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kBadEnum, "field", -1);
  o.field = -1;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kBadEnum, "field", -1);

  // An ellipsoid: volumetric, all three semi-axes > 0; radius the enclosing sphere's.
  o = valid_obstacle();
  o.field = obstacle_t::FIELD_VOLUMETRIC;
  o.semi_axes[0] = 0.1;
  o.semi_axes[1] = 0.3;
  o.semi_axes[2] = 0.2;
  assert_true(dmpfield::nodes::check_obstacle(o).ok());
  const dmpfield::Obstacle ellipsoid = dmpfield::nodes::obstacle_from_entry(o, defaults, 0.0);
  assert_int_equal(ellipsoid.semi_axes.size(), 3);
  assert_true(ellipsoid.semi_axes[1] == 0.3);
  assert_true(ellipsoid.radius == 0.3);
  assert_true(ellipsoid.is_valid());
  // ... not with another method, not with a zero, negative or NaN semi-axis.
  obstacle_t bad = o;
  bad.field = obstacle_t::FIELD_DYNAMIC;
  expect_fault(dmpfield::nodes::check_obstacle(bad), MessageFault::kBadSemiAxes, "semi_axes", 0);
  assert_true(
      dmpfield::nodes::describe(dmpfield::nodes::check_obstacle(bad)).find("FIELD_VOLUMETRIC") !=
      std::string::npos);
  bad = o;
  bad.semi_axes[1] = 0.0;
  expect_fault(dmpfield::nodes::check_obstacle(bad), MessageFault::kBadSemiAxes, "semi_axes", 1);
  bad = o;
  bad.semi_axes[2] = -0.1;
  expect_fault(dmpfield::nodes::check_obstacle(bad), MessageFault::kBadSemiAxes, "semi_axes", 2);
  bad = o;
  bad.semi_axes[0] = kNaN;
  expect_fault(dmpfield::nodes::check_obstacle(bad), MessageFault::kNonFinite, "semi_axes", 0);
  // The largest semi-axis is held to max_radius, like the radius.
  dmpfield::ObstacleBounds bounds;
  bounds.max_radius = 0.25;
  expect_fault(dmpfield::nodes::check_obstacle_bounds(o, bounds), MessageFault::kAboveBound,
               "semi_axes", 1);
  bounds.max_radius = 0.3;
  assert_true(dmpfield::nodes::check_obstacle_bounds(o, bounds).ok());

  // Through the one handler: the refused entries are counted with their reason, never applied.
  obstacles_t msg{};
  msg.sender_id = 1;
  bad = o;
  bad.id = 5;
  bad.field = obstacle_t::FIELD_STEERING;
  obstacle_t unknown = valid_obstacle();
  unknown.id = 6;
  unknown.field = 9;
  msg.obstacles = {o, bad, unknown};
  msg.num_obstacles = 3;
  dmpfield::ObstacleSet table(3);
  dmpfield::nodes::ObstacleOwners owners;
  std::vector<std::string> reasons;
  const int applied = dmpfield::nodes::apply_obstacles(
      msg, 0, 0.0, dmpfield::Obstacle{}, bounds, table, owners,
      [&reasons](dmpfield::nodes::ObstacleRefusal refusal, auto reason) {
        assert_true(refusal == dmpfield::nodes::ObstacleRefusal::kInvalid);
        reasons.push_back(reason());
      });
  assert_int_equal(applied, 1);
  assert_int_equal(table.size(), 1);
  assert_int_equal(reasons.size(), 2);
  assert_true(reasons[0].find("(id 5): semi_axes[0]") != std::string::npos);
  assert_true(reasons[1].find("(id 6): field = 9") != std::string::npos);
}

// Valid entries of each shape (issue 18): a box, a capsule, a plane, each with its own fields.
obstacle_t valid_box() {
  obstacle_t o = valid_obstacle();
  o.shape = obstacle_t::SHAPE_BOX;
  o.radius = 0.0;
  o.half_extents[0] = 0.1;
  o.half_extents[1] = 0.2;
  o.half_extents[2] = 0.3;
  o.orientation[0] = std::cos(0.25);  // 0.5 rad about z
  o.orientation[3] = std::sin(0.25);
  return o;
}

obstacle_t valid_capsule() {
  obstacle_t o = valid_obstacle();
  o.shape = obstacle_t::SHAPE_CAPSULE;
  o.radius = 0.05;
  o.half_length = 0.2;
  return o;  // orientation all 0: the identity
}

obstacle_t valid_plane() {
  obstacle_t o = valid_obstacle();
  o.shape = obstacle_t::SHAPE_PLANE;
  o.radius = 0.0;
  o.normal[0] = 0.6;
  o.normal[2] = 0.8;
  return o;
}

// Every shape code is accepted with its fields and becomes its solid; an unknown code and each
// bad shape field are refused naming the field, and through the one handler they are counted
// with their reason and never applied.
void obstacle_shapes_and_their_fields(void**) {
  using dmpfield::ShapeKind;
  const dmpfield::Obstacle defaults;
  const obstacle_t sphere = valid_obstacle();
  const obstacle_t box = valid_box();
  const obstacle_t capsule = valid_capsule();
  const obstacle_t plane = valid_plane();
  const struct {
    const obstacle_t& entry;
    ShapeKind kind;
  } shapes[] = {{sphere, ShapeKind::kSphere},
                {box, ShapeKind::kBox},
                {capsule, ShapeKind::kCapsule},
                {plane, ShapeKind::kPlane}};
  for (const auto& s : shapes) {
    assert_true(dmpfield::nodes::check_obstacle(s.entry).ok());
    const dmpfield::Obstacle obstacle =
        dmpfield::nodes::obstacle_from_entry(s.entry, defaults, 0.0);
    assert_true(obstacle.shape == s.kind);
    assert_true(obstacle.is_valid());
    assert_true(dmpfield::obstacle_shape(obstacle).is_valid());
    assert_int_equal(dmpfield::nodes::code_of_shape(s.kind), s.entry.shape);
    assert_true(dmpfield::nodes::shape_of_code(s.entry.shape) == s.kind);
  }
  // The box's quaternion is its rotation: its local x axis turned 0.5 rad about z.
  const dmpfield::Obstacle turned = dmpfield::nodes::obstacle_from_entry(box, defaults, 0.0);
  ASSERT_NEAR(turned.rotation(0, 0), std::cos(0.5), 1e-12);
  ASSERT_NEAR(turned.rotation(1, 0), std::sin(0.5), 1e-12);
  // A box may be rounded (radius > 0); a capsule of half_length 0 is a sphere.
  obstacle_t o = box;
  o.radius = 0.02;
  assert_true(dmpfield::nodes::check_obstacle(o).ok());
  o = capsule;
  o.half_length = 0.0;
  assert_true(dmpfield::nodes::check_obstacle(o).ok());

  o = sphere;
  o.shape = 4;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kBadEnum, "shape", -1);
  o.shape = -1;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kBadEnum, "shape", -1);

  // The box: each half-extent finite and > 0, the orientation unit or all 0.
  for (int i = 0; i < 3; ++i) {
    for (const double bad : {0.0, -0.1}) {
      o = box;
      o.half_extents[i] = bad;
      expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNotPositive, "half_extents",
                   i);
    }
    o = box;
    o.half_extents[i] = kNaN;
    expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNonFinite, "half_extents", i);
  }
  o = box;
  o.orientation[0] *= 1.0 + 1e-5;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNotUnit, "orientation", -1);
  assert_true(
      dmpfield::nodes::describe(dmpfield::nodes::check_obstacle(o)).find("unit quaternion") !=
      std::string::npos);
  o = box;
  o.orientation[0] *= 1.0 + 1e-7;  // within the tolerance
  assert_true(dmpfield::nodes::check_obstacle(o).ok());
  o = box;
  o.orientation[1] = kInf;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNonFinite, "orientation", 1);

  // The capsule: radius > 0, half_length >= 0 and finite, the orientation unit or all 0.
  o = capsule;
  o.radius = 0.0;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNotPositive, "radius", -1);
  assert_true(dmpfield::nodes::describe(dmpfield::nodes::check_obstacle(o)).find("capsule") !=
              std::string::npos);
  o = capsule;
  o.half_length = -0.1;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNegative, "half_length", -1);
  o = capsule;
  o.half_length = kNaN;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNonFinite, "half_length", -1);
  o = capsule;
  o.orientation[2] = 0.5;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNotUnit, "orientation", -1);

  // The plane: a unit normal (a zero one too is refused).
  for (const double scale : {0.0, 0.5, 1.0 + 1e-5}) {
    o = plane;
    for (double& n : o.normal) n *= scale;
    expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNotUnit, "normal", -1);
  }
  o = plane;
  o.normal[1] = kNaN;
  expect_fault(dmpfield::nodes::check_obstacle(o), MessageFault::kNonFinite, "normal", 1);

  // The fields a shape does not use must be 0, semi_axes only with a sphere.
  const struct {
    const obstacle_t& base;
    const char* field;
    int index;
    void (*edit)(obstacle_t&);
  } unused[] = {
      {sphere, "orientation", 0, [](obstacle_t& e) { e.orientation[0] = 1.0; }},
      {sphere, "half_extents", 1, [](obstacle_t& e) { e.half_extents[1] = 0.1; }},
      {sphere, "half_length", -1, [](obstacle_t& e) { e.half_length = 0.1; }},
      {sphere, "normal", 2, [](obstacle_t& e) { e.normal[2] = 1.0; }},
      {box, "half_length", -1, [](obstacle_t& e) { e.half_length = 0.1; }},
      {box, "normal", 0, [](obstacle_t& e) { e.normal[0] = 1.0; }},
      {box, "semi_axes", 0, [](obstacle_t& e) { e.semi_axes[0] = 0.1; }},
      {capsule, "half_extents", 2, [](obstacle_t& e) { e.half_extents[2] = 0.1; }},
      {capsule, "normal", 1, [](obstacle_t& e) { e.normal[1] = 1.0; }},
      {capsule, "semi_axes", 1, [](obstacle_t& e) { e.semi_axes[1] = 0.1; }},
      {plane, "orientation", 0, [](obstacle_t& e) { e.orientation[0] = 1.0; }},
      {plane, "half_extents", 0, [](obstacle_t& e) { e.half_extents[0] = 0.1; }},
      {plane, "half_length", -1, [](obstacle_t& e) { e.half_length = 0.1; }},
      {plane, "semi_axes", 2, [](obstacle_t& e) { e.semi_axes[2] = 0.1; }},
  };
  for (const auto& u : unused) {
    o = u.base;
    if (std::string(u.field) == "semi_axes") o.field = obstacle_t::FIELD_VOLUMETRIC;
    u.edit(o);
    const MessageCheck check = dmpfield::nodes::check_obstacle(o);
    expect_fault(check, MessageFault::kNotOfShape, u.field, u.index);
    const std::string text = dmpfield::nodes::describe(check);
    assert_true(text.find(dmpfield::nodes::shape_code_name(u.base.shape)) != std::string::npos);
    assert_true(text.find("expected 0") != std::string::npos);
  }

  // Through the one handler: counted with the reason (the field), never applied.
  obstacles_t msg{};
  msg.sender_id = 1;
  obstacle_t flat = box;
  flat.id = 5;
  flat.half_extents[2] = 0.0;
  obstacle_t unknown = plane;
  unknown.id = 6;
  unknown.shape = 9;
  obstacle_t tilted = plane;
  tilted.id = 7;
  tilted.normal[0] = 1.0;
  msg.obstacles = {box, flat, unknown, tilted, capsule};
  msg.obstacles.back().id = 8;
  msg.num_obstacles = 5;
  dmpfield::ObstacleSet table(3);  // 3-D
  dmpfield::nodes::ObstacleOwners owners;
  std::vector<std::string> reasons;
  const int applied = dmpfield::nodes::apply_obstacles(
      msg, 0, 0.0, dmpfield::Obstacle{}, dmpfield::ObstacleBounds{}, table, owners,
      [&reasons](dmpfield::nodes::ObstacleRefusal refusal, auto reason) {
        assert_true(refusal == dmpfield::nodes::ObstacleRefusal::kInvalid);
        reasons.push_back(reason());
      });
  assert_int_equal(applied, 2);
  assert_int_equal(table.size(), 2);
  assert_int_equal(reasons.size(), 3);
  assert_true(reasons[0].find("(id 5): half_extents[2] = 0, expected > 0") != std::string::npos);
  assert_true(reasons[1].find("(id 6): shape = 9") != std::string::npos);
  assert_true(reasons[2].find("(id 7): normal has norm") != std::string::npos);
}

// Each shape's bounds (obstacle_bounds.hpp): a box's |half_extents| + radius and a capsule's
// half_length + radius at most max_radius; the centre (a plane's point) in the workspace box; a
// plane's extent is unbounded.
void obstacle_shape_bounds(void**) {
  dmpfield::ObstacleBounds bounds;
  bounds.max_radius = 0.5;
  obstacle_t box = valid_box();  // |(0.1, 0.2, 0.3)| = 0.374 m
  assert_true(dmpfield::nodes::check_obstacle_bounds(box, bounds).ok());
  box.radius = 0.13;  // 0.504 m
  MessageCheck check = dmpfield::nodes::check_obstacle_bounds(box, bounds);
  expect_fault(check, MessageFault::kAboveBound, "|half_extents| + radius", -1);
  ASSERT_NEAR(check.value, std::sqrt(0.14) + 0.13, 1e-12);
  ASSERT_NEAR(check.bound, 0.5, 0.0);
  box = valid_box();
  box.half_extents[0] = 0.45;  // each half-extent within 0.5, the corner not
  expect_fault(dmpfield::nodes::check_obstacle_bounds(box, bounds), MessageFault::kAboveBound,
               "|half_extents| + radius", -1);
  obstacle_t capsule = valid_capsule();  // 0.2 + 0.05
  assert_true(dmpfield::nodes::check_obstacle_bounds(capsule, bounds).ok());
  capsule.half_length = 0.46;
  check = dmpfield::nodes::check_obstacle_bounds(capsule, bounds);
  expect_fault(check, MessageFault::kAboveBound, "half_length + radius", -1);
  assert_true(dmpfield::nodes::describe(check).find("expected at most 0.5") != std::string::npos);
  capsule = valid_capsule();
  capsule.radius = 0.6;
  expect_fault(dmpfield::nodes::check_obstacle_bounds(capsule, bounds), MessageFault::kAboveBound,
               "radius", -1);
  // A plane's point in the box, its offset within max_radius; nothing bounds its extent.
  obstacle_t plane = valid_plane();
  assert_true(dmpfield::nodes::check_obstacle_bounds(plane, bounds).ok());
  plane.position[2] = bounds.workspace.min.z() - 0.1;
  expect_fault(dmpfield::nodes::check_obstacle_bounds(plane, bounds), MessageFault::kOutsideBox,
               "position", 2);
  plane = valid_plane();
  plane.radius = 0.6;
  expect_fault(dmpfield::nodes::check_obstacle_bounds(plane, bounds), MessageFault::kAboveBound,
               "radius", -1);
  for (const obstacle_t& shape : {valid_box(), valid_capsule(), valid_plane()}) {
    obstacle_t o = shape;
    o.position[0] = bounds.workspace.max.x() + 1.0;
    expect_fault(dmpfield::nodes::check_obstacle_bounds(o, bounds), MessageFault::kOutsideBox,
                 "position", 0);
    o = shape;
    o.velocity[1] = bounds.max_speed + 1.0;
    expect_fault(dmpfield::nodes::check_obstacle_bounds(o, bounds), MessageFault::kAboveBound,
                 "|velocity|", -1);
  }
  ASSERT_NEAR(
      dmpfield::largest_extent(dmpfield::ShapeKind::kCapsule, Eigen::Vector3d::Zero(), 0.2, 0.05),
      0.25, 1e-15);
}

// The checks and the conversion agree (a property, over 50 000 entries of random shape fields
// drawn from the values that sit on the checks' edges): every entry check_obstacle accepts becomes
// a valid Obstacle with a valid solid, and the entries it refuses are refused for a field of the
// entry (never "ok" with a solid the geometry cannot use).
void accepted_entries_become_valid_solids(void**) {
  std::mt19937 random(18);
  const double edges[] = {0.0,  1.0, -1.0, 0.5,  1.0 + 1e-7, 1.0 - 1e-7, 1.0 + 1e-5, 1e-300, 0.1,
                          -0.1, 2.0, kNaN, kInf, -kInf,      0.7071068,  0.7071067,  1e308,  3.0};
  const auto draw = [&]() {
    if (random() % 3 == 0) return std::uniform_real_distribution<double>(-1.5, 1.5)(random);
    return edges[random() % (sizeof(edges) / sizeof(edges[0]))];
  };
  const dmpfield::Obstacle defaults;
  int accepted[4] = {0, 0, 0, 0};
  for (int n = 0; n < 50000; ++n) {
    obstacle_t o = valid_obstacle();
    o.shape = static_cast<std::int8_t>(random() % 5);  // 4: unknown
    o.field = static_cast<std::int8_t>(random() % 6);
    // The fields the shape uses: a valid value or random edges; the others mostly 0, else random
    // edges (which must be refused).
    const bool box = o.shape == obstacle_t::SHAPE_BOX;
    const bool capsule = o.shape == obstacle_t::SHAPE_CAPSULE;
    const bool plane = o.shape == obstacle_t::SHAPE_PLANE;
    const auto pick = [&](bool used) { return used ? random() % 2 : random() % 4 == 0; };
    if (random() % 2) o.radius = std::fabs(draw());
    if (pick(box || capsule)) {
      if (random() % 2) {
        for (double& q : o.orientation) q = draw();
      } else {
        o.orientation[0] = std::cos(0.4 * n);
        o.orientation[1 + n % 3] = std::sin(0.4 * n);
      }
    }
    if (pick(box)) {
      for (double& h : o.half_extents) h = random() % 2 ? 0.1 : draw();
    }
    if (pick(capsule)) o.half_length = random() % 2 ? 0.2 : draw();
    if (pick(plane)) {
      if (random() % 2) {
        for (double& v : o.normal) v = draw();
      } else {
        o.normal[n % 3] = 1.0;
      }
    }
    if (random() % 8 == 0) {
      for (double& a : o.semi_axes) a = random() % 2 ? 0.1 : draw();
    }
    const MessageCheck check = dmpfield::nodes::check_obstacle(o);
    if (!check.ok()) {
      assert_true(std::string(check.field).size() > 0);
      continue;
    }
    ++accepted[o.shape];
    const dmpfield::Obstacle obstacle = dmpfield::nodes::obstacle_from_entry(o, defaults, 0.0);
    if (!obstacle.is_valid() || !dmpfield::obstacle_shape(obstacle).is_valid()) {
      std::fprintf(stderr,
                   "accepted but invalid: shape %d radius %g q %g %g %g %g h %g %g %g hl %g "
                   "n %g %g %g\n",
                   o.shape, o.radius, o.orientation[0], o.orientation[1], o.orientation[2],
                   o.orientation[3], o.half_extents[0], o.half_extents[1], o.half_extents[2],
                   o.half_length, o.normal[0], o.normal[1], o.normal[2]);
      fail();
    }
  }
  // Every shape was accepted often enough for the property to mean something.
  std::fprintf(stderr, "accepted per shape (sphere, box, capsule, plane): %d %d %d %d\n",
               accepted[0], accepted[1], accepted[2], accepted[3]);
  for (const int count : accepted) assert_true(count >= 200);
}

void obstacle_removal_ignores_payload(void**) {
  obstacle_t o = valid_obstacle();
  o.position[0] = kNaN;
  o.radius = -1.0;
  o.action = obstacle_t::REMOVE;
  assert_true(dmpfield::nodes::check_obstacle(o).ok());
  o.action = obstacle_t::REMOVE_ALL;
  assert_true(dmpfield::nodes::check_obstacle(o).ok());
}

void goal_checks(void**) {
  planner_goal_t goal{};
  goal.position[0] = 0.4;
  goal.has_orientation = false;
  assert_true(dmpfield::nodes::check_planner_goal(goal).ok());
  goal.has_orientation = true;
  expect_fault(dmpfield::nodes::check_planner_goal(goal), MessageFault::kZeroNorm, "orientation",
               -1);
  goal.orientation[0] = 0.9;
  goal.orientation[2] = 0.1;
  assert_true(dmpfield::nodes::check_planner_goal(goal).ok());
  goal.orientation[3] = kNaN;
  expect_fault(dmpfield::nodes::check_planner_goal(goal), MessageFault::kNonFinite, "orientation",
               3);
  goal.position[2] = kInf;
  expect_fault(dmpfield::nodes::check_planner_goal(goal), MessageFault::kNonFinite, "position", 2);
  // The rhythmic commands read neither position nor orientation; AMPLITUDE its bounded factor.
  goal.command = planner_goal_t::STOP;
  assert_true(dmpfield::nodes::check_planner_goal(goal).ok());
  goal.command = planner_goal_t::AMPLITUDE;
  for (const double amplitude : {0.0, 0.6, dmpfield::nodes::kMaxGoalAmplitude}) {
    goal.amplitude = amplitude;
    assert_true(dmpfield::nodes::check_planner_goal(goal).ok());
  }
  goal.amplitude = kNaN;
  expect_fault(dmpfield::nodes::check_planner_goal(goal), MessageFault::kNonFinite, "amplitude",
               -1);
  goal.amplitude = -0.1;
  expect_fault(dmpfield::nodes::check_planner_goal(goal), MessageFault::kNegative, "amplitude", -1);
  goal.amplitude = dmpfield::nodes::kMaxGoalAmplitude + 0.1;
  expect_fault(dmpfield::nodes::check_planner_goal(goal), MessageFault::kAboveBound, "amplitude",
               -1);
  goal.command = 3;
  expect_fault(dmpfield::nodes::check_planner_goal(goal), MessageFault::kBadEnum, "command", -1);
  goal.command = -1;
  expect_fault(dmpfield::nodes::check_planner_goal(goal), MessageFault::kBadEnum, "command", -1);
}

template <class Message>
std::vector<std::uint8_t> encode(const Message& msg) {
  std::vector<std::uint8_t> bytes(msg.getEncodedSize());
  assert_true(msg.encode(bytes.data(), 0, static_cast<int>(bytes.size())) ==
              static_cast<int>(bytes.size()));
  return bytes;
}

// Overwrites the big-endian num_joints at byte 16 of an encoded command.
void set_count(std::vector<std::uint8_t>& bytes, std::int32_t count) {
  const auto value = static_cast<std::uint32_t>(count);
  for (int i = 0; i < 4; ++i) bytes[16 + i] = static_cast<std::uint8_t>(value >> (24 - 8 * i));
}

void bounded_decode_accepts_valid(void**) {
  iiwa_command_t sent = valid_command();
  sent.status_utime = 123456;
  sent.joint_velocity[6] = -0.7;
  const std::vector<std::uint8_t> bytes = encode(sent);
  iiwa_command_t received{};
  assert_true(
      dmpfield::nodes::decode_bounded(received, bytes.data(), static_cast<int>(bytes.size()), 8));
  assert_int_equal(received.num_joints, 7);
  assert_int_equal(received.status_utime, 123456);
  ASSERT_NEAR(received.joint_velocity[6], -0.7, 0.0);
}

void bounded_decode_refuses_bad_counts(void**) {
  std::vector<std::uint8_t> bytes = encode(valid_command());
  iiwa_command_t received{};
  for (const std::int32_t count : {-1, -2147483647, 8, 1 << 30}) {
    set_count(bytes, count);
    assert_false(
        dmpfield::nodes::decode_bounded(received, bytes.data(), static_cast<int>(bytes.size()), 8));
  }
  assert_false(dmpfield::nodes::decode_bounded(received, bytes.data(), 10, 8));
}

// The byte offset of the int32 length of the string field that holds "MARKER" in an encoded
// message (lcm-gen writes the length, NUL included, then the characters and the NUL).
int marker_length_offset(const std::vector<std::uint8_t>& bytes) {
  const std::string marker = "MARKER";
  const auto at = std::search(bytes.begin(), bytes.end(), marker.begin(), marker.end());
  assert_true(at != bytes.end() && at - bytes.begin() >= 4);
  return static_cast<int>(at - bytes.begin()) - 4;
}

void set_int32(std::vector<std::uint8_t>& bytes, int offset, std::int32_t value) {
  const auto bits = static_cast<std::uint32_t>(value);
  for (int i = 0; i < 4; ++i) bytes[offset + i] = static_cast<std::uint8_t>(bits >> (24 - 8 * i));
}

iiwa_status_t marked_status(int num_joints) {
  iiwa_status_t status{};
  status.num_joints = num_joints;
  for (auto* joints : {&status.joint_position_measured, &status.joint_velocity_estimated,
                       &status.joint_velocity_commanded, &status.joint_torque_measured}) {
    joints->assign(num_joints, 0.0);
  }
  status.fault = "MARKER";
  return status;
}

dmpfield::planner_state_t marked_state() {
  dmpfield::planner_state_t state{};
  state.fault = "MARKER";
  state.num_links = 5;
  state.link_clearance.assign(5, 0.0);
  state.link_clearance[0] = 0.125;
  return state;
}

// The offsets bounded_decode.hpp computes for the string fields and PLANNER_STATE's num_links
// are where lcm-gen's encoder writes them.
void string_offsets_match_the_encoding(void**) {
  for (const int joints : {0, 2, 7}) {
    assert_int_equal(marker_length_offset(encode(marked_status(joints))),
                     dmpfield::nodes::iiwa_status_fault_offset(joints));
  }
  const std::vector<std::uint8_t> state = encode(marked_state());
  assert_int_equal(marker_length_offset(state), dmpfield::nodes::kPlannerStateFaultOffset);
  const int links_at = dmpfield::nodes::planner_state_num_links_offset(7);  // "MARKER" and NUL
  assert_int_equal(dmpfield::nodes::read_int32(state.data(), links_at), 5);
  dmpfield::planner_state_t received{};
  assert_true(
      dmpfield::nodes::decode_message(received, state.data(), static_cast<int>(state.size())));
  assert_int_equal(received.num_links, 5);
  ASSERT_NEAR(received.link_clearance[0], 0.125, 0.0);
}

// The planner's states and PLANNER_STATE's codes, two tables (the domain and the wire): every
// state has a code of its own that reads back as that state and name, and a code that is no
// state reads as "unknown".
void planner_state_codes_round_trip(void**) {
  bool used[256] = {};
  for (int k = 0; k < dmpfield::kPlannerStateCount; ++k) {
    const auto state = static_cast<dmpfield::PlannerState>(k);
    const std::int8_t code = dmpfield::nodes::state_code(state);
    assert_true(code >= 0);
    assert_false(used[code]);
    used[code] = true;
    dmpfield::PlannerState back = dmpfield::PlannerState::kFault;
    assert_true(dmpfield::nodes::state_of_code(code, &back));
    assert_true(back == state);
    assert_string_equal(dmpfield::nodes::state_name(code), dmpfield::to_string(state));
  }
  assert_int_equal(dmpfield::nodes::state_code(dmpfield::PlannerState::kRunning),
                   dmpfield::planner_state_t::RUNNING);
  assert_int_equal(dmpfield::nodes::state_code(dmpfield::PlannerState::kGoalBlocked),
                   dmpfield::planner_state_t::GOAL_BLOCKED);
  assert_string_equal(dmpfield::nodes::state_name(100), "unknown");
  assert_string_equal(dmpfield::nodes::state_name(-1), "unknown");
}

// lcm-gen's decode of a string whose length is 0 throws std::length_error, one of INT32_MIN
// reads 2 GiB past the message (tools/fuzz found it with IIWA_STATUS.fault): both
// string-carrying types are refused as undecodable instead, and so is a PLANNER_STATE whose
// num_links the datagram cannot hold.
void string_lengths_of_zero_or_below_are_refused(void**) {
  std::vector<std::uint8_t> status = encode(marked_status(7));
  std::vector<std::uint8_t> state = encode(marked_state());
  const int status_size = static_cast<int>(status.size());
  const int state_size = static_cast<int>(state.size());
  iiwa_status_t received{};
  dmpfield::planner_state_t received_state{};
  assert_true(dmpfield::nodes::receive_iiwa_status(status.data(), status_size, 7, received).ok());
  assert_string_equal(received.fault.c_str(), "MARKER");
  const int status_at = marker_length_offset(status);
  const int state_at = marker_length_offset(state);
  for (const std::int32_t length : {0, -1, -2147483647 - 1, 1 << 30}) {
    set_int32(status, status_at, length);
    expect_fault(dmpfield::nodes::receive_iiwa_status(status.data(), status_size, 7, received),
                 MessageFault::kUndecodable, "iiwa_status_t", -1);
    set_int32(state, state_at, length);
    assert_false(dmpfield::nodes::decode_message(received_state, state.data(), state_size));
  }
  state = encode(marked_state());
  for (const std::int32_t links : {-1, 1 << 30, 2147483647}) {
    set_int32(state, dmpfield::nodes::planner_state_num_links_offset(7), links);
    assert_false(dmpfield::nodes::decode_message(received_state, state.data(), state_size));
  }
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(command_valid_passes),
    cmocka_unit_test(command_wrong_num_joints),
    cmocka_unit_test(command_array_size_mismatch),
    cmocka_unit_test(command_nan_and_inf),
    cmocka_unit_test(status_checks_every_array),
    cmocka_unit_test(obstacles_framing),
    cmocka_unit_test(obstacle_valid_with_default_gains),
    cmocka_unit_test(obstacle_bad_fields),
    cmocka_unit_test(obstacle_fields_and_semi_axes),
    cmocka_unit_test(obstacle_shapes_and_their_fields),
    cmocka_unit_test(obstacle_shape_bounds),
    cmocka_unit_test(accepted_entries_become_valid_solids),
    cmocka_unit_test(obstacle_removal_ignores_payload),
    cmocka_unit_test(goal_checks),
    cmocka_unit_test(bounded_decode_accepts_valid),
    cmocka_unit_test(bounded_decode_refuses_bad_counts),
    cmocka_unit_test(string_offsets_match_the_encoding),
    cmocka_unit_test(planner_state_codes_round_trip),
    cmocka_unit_test(string_lengths_of_zero_or_below_are_refused))
// clang-format on
