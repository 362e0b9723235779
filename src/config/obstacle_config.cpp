// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/config/obstacle_config.hpp"

#include <algorithm>

#include <Eigen/Geometry>

namespace dmpfield {
namespace {

Schema<Obstacle> make_field_schema() {
  Schema<Obstacle> s("obstacle field");
  s.number("min_distance", &Obstacle::min_distance, "position", Range::positive(),
           "the surface distance is clamped to at least this, so the field stays finite on and "
           "inside the sphere");
  s.choice("field", &Obstacle::field,
           {{"dynamic", FieldType::kDynamic},
            {"static", FieldType::kStatic},
            {"steering", FieldType::kSteering},
            {"volumetric", FieldType::kVolumetric},
            {"modulation", FieldType::kModulation}},
           "`dynamic`: Park et al. 2008 (report eq. 3.3–3.8), on the velocity relative to the "
           "obstacle; `static`: Khatib (eq. 3.1); `steering`: Hoffmann et al. 2009's steering "
           "angle; `volumetric`: Ginesi et al. 2019/2021's potentials on an ellipsoid; "
           "`modulation`: the velocity turned around the sphere (after Khansari-Zadeh and "
           "Billard 2012, Huber et al. 2019) (EQUATIONS.md)");
  s.number("lambda", &Obstacle::lambda, "", Range::non_negative(), "dynamic field strength")
      .when("field", "dynamic");
  s.number("beta", &Obstacle::beta, "", Range::at_least(1.0), "dynamic field exponent")
      .when("field", "dynamic");
  s.number("eta", &Obstacle::eta, "", Range::non_negative(), "static field gain")
      .when("field", "static");
  s.number("influence", &Obstacle::influence, "position", Range::any(),
           "static field's influence radius p0")
      .bound([](const Obstacle& o) { return Range::above(o.min_distance); }, "> `min_distance`")
      .when("field", "static");
  s.number("gamma", &Obstacle::gamma, "s", Range::non_negative(),
           "steering gain γ (Hoffmann et al. 2009)")
      .when("field", "steering");
  s.number("steering_beta", &Obstacle::steering_beta, "1/rad", Range::non_negative(),
           "steering angle decay β; the default is 20/π")
      .when("field", "steering");
  s.number("steering_decay", &Obstacle::steering_decay, "1/position", Range::non_negative(),
           "the steering term carries exp(−steering_decay × surface distance); 0 is the paper's "
           "form")
      .when("field", "steering");
  s.number("volumetric_lambda", &Obstacle::volumetric_lambda, "", Range::non_negative(),
           "dynamic volumetric strength λ")
      .when("field", "volumetric");
  s.number("volumetric_beta", &Obstacle::volumetric_beta, "", Range::at_least(1.0),
           "dynamic volumetric exponent β on −cos θ")
      .when("field", "volumetric");
  s.number("volumetric_eta", &Obstacle::volumetric_eta, "", Range::positive(),
           "dynamic volumetric exponent η on the isopotential")
      .when("field", "volumetric");
  s.number("volumetric_gain", &Obstacle::volumetric_gain, "", Range::non_negative(),
           "static volumetric gain A; 0 leaves the dynamic potential alone")
      .when("field", "volumetric");
  s.number("volumetric_decay", &Obstacle::volumetric_decay, "", Range::non_negative(),
           "static volumetric decay η in A exp(−η C) / C")
      .when("field", "volumetric");
  s.number("modulation_gain", &Obstacle::modulation_gain, "", Range::positive(),
           "gain with which the DMP's z tracks the modulated velocity")
      .when("field", "modulation");
  s.number("modulation_tau", &Obstacle::modulation_tau, "s", Range::positive(),
           "the DMP's tau (C acts on tau dz/dt); dmp-planner sets it to its DMP's tau for every "
           "obstacle, configured or live")
      .when("field", "modulation");
  s.number("modulation_reach", &Obstacle::modulation_reach, "", Range::above(1.1),
           "Gamma (centre distance / radius) where the modulation's influence ends; > 1.1, "
           "the margin's edge")
      .when("field", "modulation");
  return s;
}

// rpy = [roll, pitch, yaw] (rad) into the rotation R = Rz(yaw) Ry(pitch) Rx(roll). Absent: the
// identity the obstacle already holds.
void read_rpy(const ConfigNode& value, Obstacle& o) {
  if (!value.defined()) return;
  const Eigen::VectorXd rpy = value.as_vector(3);
  o.rotation = rotation_of_rpy(rpy[0], rpy[1], rpy[2]);
}

// The keys of obstacle_schema() allowed only with some shapes, and those shapes: "box or capsule".
std::string shapes_of_key(const Schema<Obstacle>& schema, const std::string& key) {
  std::string shapes;
  for (const auto& declared : schema.keys()) {
    const KeyDoc& doc = declared.doc();
    if (doc.name != key || doc.condition_key != "shape") continue;
    shapes += (shapes.empty() ? "" : " or ") + doc.condition_value;
  }
  return shapes;
}

// A key of another shape (half_extents on a sphere), before the schema's unknown-key check: its
// value and the shapes that take it.
void reject_other_shapes_keys(const ConfigNode& entry, const Obstacle& o) {
  const Schema<Obstacle>& schema = obstacle_schema();
  const std::vector<std::string> allowed = schema.allowed(o);
  for (const std::string& key : entry.keys()) {
    const std::string shapes = shapes_of_key(schema, key);
    if (shapes.empty() || std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    entry[key].fail("no " + key + " with shape: " + to_string(o.shape) +
                    " (a key of shape: " + shapes + ")");
  }
}

// What the schema's generic checks do not say with the key's value: a key of another shape, a
// shape without a 3-D position, a capsule without a radius, semi-axes on a shape, a zero normal.
void check_shape(const ConfigNode& entry, Obstacle& o) {
  const std::string shape = to_string(o.shape);
  if (o.shape != ShapeKind::kSphere && o.position.size() != 3) {
    entry["shape"].fail("sphere: a " + shape + " needs a 3-D position (m, world frame), here " +
                        std::to_string(o.position.size()) + " entries (obstacles[].position)");
  }
  if (o.shape != ShapeKind::kSphere && entry.has("semi_axes")) {
    entry["semi_axes"].fail("no semi_axes with shape: " + shape +
                            " (semi-axes make an ellipsoid of a sphere)");
  }
  if (o.shape == ShapeKind::kCapsule && !(o.radius > 0.0)) {
    entry["radius"].fail("a number > 0 (a capsule's radius)");
  }
  if (o.shape == ShapeKind::kPlane) {
    const double length = o.normal.norm();
    if (!(length > 1e-9)) entry["normal"].fail("a nonzero vector (the plane's outward normal)");
    o.normal /= length;
  }
}

Schema<Obstacle> make_obstacle_schema() {
  Schema<Obstacle> s("obstacles");
  s.list("position", &Obstacle::position, ListSize::named("D"), "position", Range::any(),
         "centre o at t = 0")
      .required("[0.5, 0.5, 0.5]");
  s.list("velocity", &Obstacle::velocity, ListSize::named("D"), "position/s", Range::any(),
         "constant velocity: o(t) = o + velocity t")
      .absent("zeros", "[0, 0, 0.1]");
  s.number("radius", &Obstacle::radius, "position", Range::non_negative(),
           "the margin every shape is dilated by: a sphere's radius r (0: a point), a capsule's "
           "(> 0), the rounding of a box's edges, a plane's offset along its normal")
      .absent("0 (a point, a sharp box, the plane itself); a capsule needs one > 0", "0.05");
  s.include(obstacle_field_schema());
  s.list("semi_axes", &Obstacle::semi_axes, ListSize::named("D"), "position", Range::positive(),
         "the ellipsoid's semi-axes along the coordinate axes (a sphere's only)")
      .absent("the sphere of the radius", "[0.3, 0.2, 0.1]")
      .when("field", "volumetric");
  s.choice("shape", &Obstacle::shape,
           {{"sphere", ShapeKind::kSphere},
            {"box", ShapeKind::kBox},
            {"capsule", ShapeKind::kCapsule},
            {"plane", ShapeKind::kPlane}},
           "the solid, a core dilated by `radius` (EQUATIONS.md, \"Shapes\"): `sphere` (a point, "
           "any D); `box`, `capsule` and `plane` need a 3-D position (m, world frame)");
  s.list("half_extents", &Obstacle::half_extents, ListSize::of(3), "position", Range::positive(),
         "the box's half sizes along its local x, y, z")
      .required("[0.2, 0.1, 0.01]")
      .when("shape", "box");
  s.custom("rpy", "list of 3 numbers", read_rpy,
           "roll, pitch, yaw (rad) of the box's frame in the world: R = Rz(yaw) Ry(pitch) Rx(roll)")
      .absent("zeros (the world's axes)", "[0, 0, 0.5]")
      .when("shape", "box");
  s.number("half_length", &Obstacle::half_length, "position", Range::non_negative(),
           "half the length of the capsule's segment, along its local z (0: a sphere)")
      .when("shape", "capsule");
  s.custom("rpy", "list of 3 numbers", read_rpy,
           "roll, pitch, yaw (rad) of the capsule's frame (its axis the local z): R = Rz(yaw) "
           "Ry(pitch) "
           "Rx(roll)")
      .absent("zeros (the axis along the world's z)", "[1.5708, 0, 0]")
      .when("shape", "capsule");
  s.list("normal", &Obstacle::normal, ListSize::of(3), "", Range::any(),
         "the plane's outward normal (normalised on reading; the solid is the half-space behind "
         "the plane through `position`)")
      .required("[0, 0, 1]")
      .range_text("length > 1e-9")
      .when("shape", "plane");
  s.before_unknown_keys(reject_other_shapes_keys);
  s.validate(check_shape);
  s.validate([](const ConfigNode& entry, Obstacle& o) { entry.checked([&] { o.validate(); }); });
  return s;
}

}  // namespace

const Schema<Obstacle>& obstacle_field_schema() {
  static const Schema<Obstacle> schema = make_field_schema();
  return schema;
}

const Schema<Obstacle>& obstacle_schema() {
  static const Schema<Obstacle> schema = make_obstacle_schema();
  return schema;
}

Obstacle parse_obstacle(const ConfigNode& entry, int dimensions) {
  Obstacle obstacle;
  obstacle.velocity = FieldVector::Zero(dimensions);
  obstacle_schema().read(entry, obstacle,
                         ListSizes("D", dimensions, "the position part of the demonstration"));
  return obstacle;
}

std::vector<Obstacle> parse_obstacles(const ConfigNode& section, int dimensions) {
  std::vector<Obstacle> obstacles;
  if (!section.defined()) return obstacles;
  const std::vector<ConfigNode> entries = section.elements();
  if (!entries.empty() && dimensions == 0) {
    section.fail_with("obstacles act on the position part, but the demonstration has none");
  }
  if (!entries.empty() && dimensions > kMaxFieldDimension) {
    section.fail_with("obstacles act on at most " + std::to_string(kMaxFieldDimension) +
                      " dimensions, the demonstration has " + std::to_string(dimensions));
  }
  for (const ConfigNode& entry : entries) obstacles.push_back(parse_obstacle(entry, dimensions));
  return obstacles;
}

}  // namespace dmpfield
