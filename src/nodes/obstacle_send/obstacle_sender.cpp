// SPDX-License-Identifier: BSD-3-Clause
#include "obstacle_send/obstacle_sender.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Core>

#include "common/obstacle_messages.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"

namespace dmpfield::nodes {
namespace {

constexpr double kDefaultRadius = 0.05;  // m
constexpr double kMaxRate = 10000.0;     // Hz
constexpr double kMaxDuration = 1e6;     // s

}  // namespace

const std::vector<std::string>& obstacle_send_options() {
  static const std::vector<std::string> options = {
      "--id",       "--position", "--velocity", "--radius",  "--semi-axes",
      "--field",    "--lambda",   "--beta",     "--eta",     "--influence",
      "--lifetime", "--rate",     "--duration", "--lcm-url", "--key"};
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
  o.radius = command_line.number("--radius", kDefaultRadius, 0.0, inf);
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
  return options;
}

obstacle_t obstacle_at(const obstacle_t& obstacle, double elapsed) {
  obstacle_t moved = obstacle;
  move_centre(Eigen::Map<Eigen::Vector3d>(moved.position),
              Eigen::Map<const Eigen::Vector3d>(obstacle.velocity), elapsed);
  return moved;
}

}  // namespace dmpfield::nodes
