// SPDX-License-Identifier: BSD-3-Clause
#include "obstacle_send/obstacle_sender.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/obstacle_messages.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"

namespace dmpfield::nodes {
namespace {

constexpr double kDefaultRadius = 0.05;  // m, a sphere's and a capsule's
constexpr double kMaxRate = 10000.0;     // Hz
constexpr double kMaxDuration = 1e6;     // s
constexpr double kMinNormal = 1e-9;      // the smallest --normal that is normalised

// Throws "--normal '0,0,1' with --shape box, expected it with --shape plane only" when flag is
// given and the shape does not use it (allowed false).
void only_with(const CommandLine& command_line, const char* flag, bool allowed, const char* shapes,
               int shape) {
  if (command_line.has(flag) && !allowed) {
    throw std::invalid_argument(std::string(flag) + " '" + command_line.text(flag, "") +
                                "' with --shape " + shape_code_name(shape) + ", expected it with " +
                                shapes + " only");
  }
}

// --shape and its parameters (--radius, --half-extents, --rpy, --half-length, --normal) into o.
void parse_shape(const CommandLine& command_line, obstacle_t& o) {
  const std::string shape = command_line.text("--shape", "sphere");
  const std::optional<int> code = shape_code(shape);
  if (!code) {
    throw std::invalid_argument("--shape '" + shape + "': expected sphere, box, capsule or plane");
  }
  o.shape = static_cast<std::int8_t>(*code);
  const bool box = o.shape == obstacle_t::SHAPE_BOX;
  const bool capsule = o.shape == obstacle_t::SHAPE_CAPSULE;
  const bool plane = o.shape == obstacle_t::SHAPE_PLANE;
  only_with(command_line, "--half-extents", box, "--shape box", o.shape);
  only_with(command_line, "--rpy", box || capsule, "--shape box or capsule", o.shape);
  only_with(command_line, "--half-length", capsule, "--shape capsule", o.shape);
  only_with(command_line, "--normal", plane, "--shape plane", o.shape);
  const double inf = std::numeric_limits<double>::infinity();
  // A sphere's and a capsule's radius; a box's rounding and a plane's offset default to 0.
  o.radius = command_line.number("--radius", box || plane ? 0.0 : kDefaultRadius, 0.0, inf);
  if (capsule && !(o.radius > 0.0)) {
    throw std::invalid_argument("--radius " + command_line.text("--radius", "") +
                                " with --shape capsule, expected r > 0 in m");
  }
  if (box) {
    if (!command_line.has("--half-extents")) {
      throw std::invalid_argument("--shape box needs --half-extents a,b,c (m, each > 0)");
    }
    const std::array<double, 3> h = command_line.vector3("--half-extents", {0.0, 0.0, 0.0});
    for (int i = 0; i < 3; ++i) {
      if (!(h[i] > 0.0)) {
        throw std::invalid_argument("--half-extents '" + command_line.text("--half-extents", "") +
                                    "': entry " + std::to_string(i) +
                                    " is not > 0, expected a,b,c in m, each > 0");
      }
      o.half_extents[i] = h[i];
    }
  }
  if (capsule) {
    if (!command_line.has("--half-length")) {
      throw std::invalid_argument(
          "--shape capsule needs --half-length h (m, >= 0: half the distance between the centres "
          "of its end caps)");
    }
    o.half_length = command_line.number("--half-length", 0.0, 0.0, inf);
  }
  if ((box || capsule) && command_line.has("--rpy")) {
    const std::array<double, 3> rpy = command_line.vector3("--rpy", {0.0, 0.0, 0.0});
    const Eigen::Quaterniond q = quaternion_of_rpy(rpy[0], rpy[1], rpy[2]);
    o.orientation[0] = q.w();
    o.orientation[1] = q.x();
    o.orientation[2] = q.y();
    o.orientation[3] = q.z();
  }
  if (plane) {
    if (!command_line.has("--normal")) {
      throw std::invalid_argument(
          "--shape plane needs --normal nx,ny,nz (the outward normal; --position a point on the "
          "plane)");
    }
    const std::array<double, 3> n = command_line.vector3("--normal", {0.0, 0.0, 0.0});
    const Eigen::Vector3d normal(n[0], n[1], n[2]);
    if (!(normal.norm() >= kMinNormal)) {
      throw std::invalid_argument("--normal '" + command_line.text("--normal", "") +
                                  "': expected a nonzero vector nx,ny,nz (it is normalised)");
    }
    const Eigen::Vector3d unit = normal.normalized();
    for (int i = 0; i < 3; ++i) o.normal[i] = unit[i];
  }
}

}  // namespace

std::optional<int> shape_code(const std::string& name) {
  for (const ShapeKind kind :
       {ShapeKind::kSphere, ShapeKind::kBox, ShapeKind::kCapsule, ShapeKind::kPlane}) {
    if (name == to_string(kind)) return code_of_shape(kind);
  }
  return std::nullopt;
}

Eigen::Quaterniond quaternion_of_rpy(double roll, double pitch, double yaw) {
  return Eigen::Quaterniond(rotation_of_rpy(roll, pitch, yaw));
}

const std::vector<std::string>& obstacle_send_options() {
  static const std::vector<std::string> options = {
      "--id",       "--position",     "--velocity", "--radius",      "--semi-axes",
      "--field",    "--lambda",       "--beta",     "--eta",         "--influence",
      "--lifetime", "--rate",         "--duration", "--lcm-url",     "--key",
      "--shape",    "--half-extents", "--rpy",      "--half-length", "--normal"};
  return options;
}

const std::vector<std::string>& obstacle_send_switches() {
  static const std::vector<std::string> switches = {"--remove", "--remove-all", "--help"};
  return switches;
}

ObstacleSendOptions parse_obstacle_send(const CommandLine& command_line) {
  ObstacleSendOptions options;
  obstacle_t& o = options.obstacle;
  options.lcm_url = lcm_url(command_line);
  options.key = key_option(command_line);
  const bool remove = command_line.has("--remove");
  const bool remove_all = command_line.has("--remove-all");
  if (remove && remove_all) {
    throw std::invalid_argument("--remove and --remove-all given together, expected one");
  }
  o.action = remove_all ? obstacle_t::REMOVE_ALL
                        : (remove ? obstacle_t::REMOVE : obstacle_t::ADD_OR_UPDATE);
  if (!remove_all && !command_line.has("--id")) {
    throw std::invalid_argument("--id is missing, expected an integer obstacle id");
  }
  o.id = static_cast<int>(command_line.integer("--id", 0, std::numeric_limits<int>::min(),
                                               std::numeric_limits<int>::max()));
  if (o.action == obstacle_t::ADD_OR_UPDATE && !command_line.has("--position")) {
    throw std::invalid_argument("--position is missing, expected x,y,z in m");
  }
  const std::array<double, 3> position = command_line.vector3("--position", {0.0, 0.0, 0.0});
  const std::array<double, 3> velocity = command_line.vector3("--velocity", {0.0, 0.0, 0.0});
  for (int i = 0; i < 3; ++i) {
    o.position[i] = position[i];
    o.velocity[i] = velocity[i];
  }
  const double inf = std::numeric_limits<double>::infinity();
  parse_shape(command_line, o);
  const std::string field = command_line.text("--field", "");
  o.field = obstacle_t::FIELD_DEFAULT;
  if (!field.empty()) {
    bool known = false;
    for (const FieldType type : {FieldType::kStatic, FieldType::kDynamic, FieldType::kSteering,
                                 FieldType::kVolumetric, FieldType::kModulation}) {
      if (field == to_string(type)) {
        o.field = code_of_field(type);
        known = true;
      }
    }
    if (!known) {
      throw std::invalid_argument(
          "--field '" + field + "': expected static, dynamic, steering, volumetric or modulation");
    }
  }
  if (command_line.has("--semi-axes")) {
    const std::array<double, 3> axes = command_line.vector3("--semi-axes", {0.0, 0.0, 0.0});
    for (int i = 0; i < 3; ++i) {
      if (!(std::isfinite(axes[i]) && axes[i] > 0.0)) {
        throw std::invalid_argument("--semi-axes: entry " + std::to_string(i) + " = " +
                                    std::to_string(axes[i]) + ", expected a,b,c in m, each > 0");
      }
      o.semi_axes[i] = axes[i];
    }
    if (o.field != obstacle_t::FIELD_VOLUMETRIC) {
      throw std::invalid_argument("--semi-axes needs --field volumetric (an ellipsoid)");
    }
    if (o.shape != obstacle_t::SHAPE_SPHERE) {
      throw std::invalid_argument(std::string("--semi-axes with --shape ") +
                                  shape_code_name(o.shape) +
                                  ", expected --shape sphere (an ellipsoid is a sphere's field)");
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  o.lambda_ = command_line.number("--lambda", nan, 0.0, inf);
  o.beta = command_line.number("--beta", nan, 1.0, inf);
  o.eta = command_line.number("--eta", nan, 0.0, inf);
  o.influence = command_line.number("--influence", nan, 0.0, inf);
  o.lifetime = command_line.number("--lifetime", 0.0, 0.0, inf);
  options.rate = command_line.number("--rate", 0.0, 0.0, kMaxRate);
  options.duration = command_line.number("--duration", 0.0, 0.0, kMaxDuration);
  if (command_line.has("--rate") != command_line.has("--duration") ||
      (command_line.has("--rate") && !(options.rate > 0.0 && options.duration > 0.0))) {
    throw std::invalid_argument(
        "--rate and --duration go together, expected both > 0 (or neither to publish once)");
  }
  // The receivers' own checks (message_checks.hpp), so that what is sent is not refused as
  // invalid; the options above name most faults first.
  const MessageCheck check = check_obstacle(o);
  if (!check.ok()) throw std::invalid_argument("the obstacle_t entry: " + describe(check));
  return options;
}

obstacle_t obstacle_at(const obstacle_t& obstacle, double elapsed) {
  obstacle_t moved = obstacle;
  move_centre(Eigen::Map<Eigen::Vector3d>(moved.position),
              Eigen::Map<const Eigen::Vector3d>(obstacle.velocity), elapsed);
  return moved;
}

}  // namespace dmpfield::nodes
