// SPDX-License-Identifier: BSD-3-Clause
#include "common/message_checks.hpp"

#include "common/bounded_decode.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "dmpfield/planner_state_t.hpp"

namespace dmpfield::nodes {
namespace {

constexpr double kMinQuaternionNorm = 1e-6;

MessageCheck fault(MessageFault kind, const char* field, int index, double value,
                   double bound = 0.0) {
  return MessageCheck{kind, field, index, value, bound};
}

MessageCheck check_count(const char* field, int count, int expected) {
  if (count != expected) return fault(MessageFault::kCountMismatch, field, -1, count, expected);
  return {};
}

MessageCheck check_size(const char* field, std::size_t size, int count) {
  if (count < 0 || size != static_cast<std::size_t>(count)) {
    return fault(MessageFault::kSizeMismatch, field, -1, static_cast<double>(size), count);
  }
  return {};
}

MessageCheck check_finite(const char* field, const double* values, int count) {
  for (int i = 0; i < count; ++i) {
    if (!std::isfinite(values[i])) return fault(MessageFault::kNonFinite, field, i, values[i]);
  }
  return {};
}

MessageCheck check_joint_array(const char* field, const std::vector<double>& values,
                               int num_joints) {
  MessageCheck check = check_size(field, values.size(), num_joints);
  if (!check.ok()) return check;
  return check_finite(field, values.data(), num_joints);
}

MessageCheck check_non_negative(const char* field, double value) {
  if (!std::isfinite(value)) return fault(MessageFault::kNonFinite, field, -1, value);
  if (value < 0.0) return fault(MessageFault::kNegative, field, -1, value);
  return {};
}

MessageCheck check_gain(const char* field, double value) {
  if (value == INFINITY) return fault(MessageFault::kInfiniteGain, field, -1, value);
  return {};
}

MessageCheck check_enum(const char* field, int value, int max) {
  if (value < 0 || value > max) return fault(MessageFault::kBadEnum, field, -1, value, max);
  return {};
}

// All three 0 (the sphere of radius) or all three > 0 with FIELD_VOLUMETRIC (an ellipsoid).
MessageCheck check_semi_axes(const obstacle_t& obstacle) {
  MessageCheck check = check_finite("semi_axes", obstacle.semi_axes, 3);
  if (!check.ok()) return check;
  const double* a = obstacle.semi_axes;
  if (a[0] == 0.0 && a[1] == 0.0 && a[2] == 0.0) return {};
  for (int i = 0; i < 3; ++i) {
    if (!(a[i] > 0.0) || obstacle.field != obstacle_t::FIELD_VOLUMETRIC) {
      return fault(MessageFault::kBadSemiAxes, "semi_axes", i, a[i], obstacle.field);
    }
  }
  return {};
}

bool all_zero(const double* values, int count) {
  for (int i = 0; i < count; ++i) {
    if (values[i] != 0.0) return false;
  }
  return true;
}

double norm(const double* values, int count) {
  double sum = 0.0;
  for (int i = 0; i < count; ++i) sum += values[i] * values[i];
  return std::sqrt(sum);
}

// The fields `shape` does not use must be 0: the first nonzero entry of `values`, named `field`.
MessageCheck check_unused(const char* field, const double* values, int count, int shape) {
  for (int i = 0; i < count; ++i) {
    if (values[i] != 0.0) {
      return fault(MessageFault::kNotOfShape, field, count > 1 ? i : -1, values[i], shape);
    }
  }
  return {};
}

MessageCheck check_unit(const char* field, const double* values, int count) {
  const double n = norm(values, count);
  if (!(std::fabs(n - 1.0) <= kShapeUnitTolerance)) {
    return fault(MessageFault::kNotUnit, field, -1, n, kShapeUnitTolerance);
  }
  return {};
}

// The shape fields of an ADD_OR_UPDATE entry with a known shape code and a finite radius >= 0
// (check_obstacle's order): see check_obstacle in the header.
MessageCheck check_shape(const obstacle_t& o) {
  MessageCheck check = check_finite("orientation", o.orientation, 4);
  if (check.ok()) check = check_finite("half_extents", o.half_extents, 3);
  if (check.ok() && !std::isfinite(o.half_length)) {
    check = fault(MessageFault::kNonFinite, "half_length", -1, o.half_length);
  }
  if (check.ok()) check = check_finite("normal", o.normal, 3);
  if (check.ok()) check = check_finite("semi_axes", o.semi_axes, 3);
  if (check.ok() && o.shape != obstacle_t::SHAPE_SPHERE) {
    check = check_unused("semi_axes", o.semi_axes, 3, o.shape);
  }
  if (!check.ok()) return check;
  switch (o.shape) {
    case obstacle_t::SHAPE_SPHERE:
      check = check_unused("orientation", o.orientation, 4, o.shape);
      if (check.ok()) check = check_unused("half_extents", o.half_extents, 3, o.shape);
      if (check.ok()) check = check_unused("half_length", &o.half_length, 1, o.shape);
      if (check.ok()) check = check_unused("normal", o.normal, 3, o.shape);
      break;
    case obstacle_t::SHAPE_BOX:
      for (int i = 0; i < 3 && check.ok(); ++i) {
        if (!(o.half_extents[i] > 0.0)) {
          check = fault(MessageFault::kNotPositive, "half_extents", i, o.half_extents[i], o.shape);
        }
      }
      if (check.ok() && !all_zero(o.orientation, 4)) {
        check = check_unit("orientation", o.orientation, 4);
      }
      if (check.ok()) check = check_unused("half_length", &o.half_length, 1, o.shape);
      if (check.ok()) check = check_unused("normal", o.normal, 3, o.shape);
      break;
    case obstacle_t::SHAPE_CAPSULE:
      if (!(o.radius > 0.0)) {
        check = fault(MessageFault::kNotPositive, "radius", -1, o.radius, o.shape);
      }
      if (check.ok() && o.half_length < 0.0) {
        check = fault(MessageFault::kNegative, "half_length", -1, o.half_length);
      }
      if (check.ok() && !all_zero(o.orientation, 4)) {
        check = check_unit("orientation", o.orientation, 4);
      }
      if (check.ok()) check = check_unused("half_extents", o.half_extents, 3, o.shape);
      if (check.ok()) check = check_unused("normal", o.normal, 3, o.shape);
      break;
    case obstacle_t::SHAPE_PLANE:
      check = check_unit("normal", o.normal, 3);
      if (check.ok()) check = check_unused("orientation", o.orientation, 4, o.shape);
      if (check.ok()) check = check_unused("half_extents", o.half_extents, 3, o.shape);
      if (check.ok()) check = check_unused("half_length", &o.half_length, 1, o.shape);
      break;
    default:
      break;  // check_enum refused it before
  }
  return check;
}

}  // namespace

const char* shape_code_name(int code) {
  switch (code) {
    case obstacle_t::SHAPE_SPHERE:
      return "sphere";
    case obstacle_t::SHAPE_BOX:
      return "box";
    case obstacle_t::SHAPE_CAPSULE:
      return "capsule";
    case obstacle_t::SHAPE_PLANE:
      return "plane";
    default:
      return "unknown";
  }
}

std::string describe(const MessageCheck& check) {
  char name[96];
  if (check.index >= 0) {
    std::snprintf(name, sizeof(name), "%s[%d]", check.field, check.index);
  } else {
    std::snprintf(name, sizeof(name), "%s", check.field);
  }
  char text[256];
  switch (check.fault) {
    case MessageFault::kNone:
      return "ok";
    case MessageFault::kCountMismatch:
      std::snprintf(text, sizeof(text), "%s = %g, expected %g", name, check.value, check.bound);
      break;
    case MessageFault::kSizeMismatch:
      std::snprintf(text, sizeof(text), "%s has %g entries, expected %g (its count field)", name,
                    check.value, check.bound);
      break;
    case MessageFault::kNonFinite:
      std::snprintf(text, sizeof(text), "%s = %g, expected a finite number", name, check.value);
      break;
    case MessageFault::kInfiniteGain:
      std::snprintf(text, sizeof(text),
                    "%s = %g, expected a finite gain (<= 0 or NaN for the planner default)", name,
                    check.value);
      break;
    case MessageFault::kNegative:
      std::snprintf(text, sizeof(text), "%s = %g, expected >= 0", name, check.value);
      break;
    case MessageFault::kBadEnum:
      std::snprintf(text, sizeof(text), "%s = %g, expected one of the constants 0..%g", name,
                    check.value, check.bound);
      break;
    case MessageFault::kUndecodable:
      std::snprintf(text, sizeof(text), "not a decodable %s", check.field);
      break;
    case MessageFault::kStale:
      std::snprintf(text, sizeof(text), "%s is %g s old at receipt, expected at most %g s", name,
                    check.value, check.bound);
      break;
    case MessageFault::kFuture:
      std::snprintf(text, sizeof(text),
                    "%s is %g s ahead of the receiver's clock, expected at most %g s", name,
                    -check.value, check.bound);
      break;
    case MessageFault::kAboveBound:
      std::snprintf(text, sizeof(text), "%s = %g, expected at most %g", name, check.value,
                    check.bound);
      break;
    case MessageFault::kOutsideBox:
      std::snprintf(text, sizeof(text), "%s = %g, outside the workspace box (its face at %g)", name,
                    check.value, check.bound);
      break;
    case MessageFault::kBadSemiAxes:
      std::snprintf(text, sizeof(text),
                    "%s = %g with field %g, expected all three semi-axes > 0 with field "
                    "FIELD_VOLUMETRIC (4), or all three 0 (the sphere of radius)",
                    name, check.value, check.bound);
      break;
    case MessageFault::kNotPositive:
      std::snprintf(text, sizeof(text), "%s = %g, expected > 0 for shape %s (%g)", name,
                    check.value, shape_code_name(static_cast<int>(check.bound)), check.bound);
      break;
    case MessageFault::kNotUnit:
      if (std::string(check.field) == "orientation") {
        std::snprintf(text, sizeof(text),
                      "%s has norm %.9g, expected a unit quaternion (w, x, y, z; norm within %g "
                      "of 1) or all 0 (the identity)",
                      name, check.value, check.bound);
      } else {
        std::snprintf(text, sizeof(text),
                      "%s has norm %.9g, expected a unit vector (norm within %g of 1)", name,
                      check.value, check.bound);
      }
      break;
    case MessageFault::kNotOfShape:
      std::snprintf(text, sizeof(text), "%s = %g, expected 0: shape %s (%g) does not use it", name,
                    check.value, shape_code_name(static_cast<int>(check.bound)), check.bound);
      break;
    case MessageFault::kZeroNorm:
      std::snprintf(text, sizeof(text), "%s has norm %g, expected a quaternion of norm >= %g", name,
                    check.value, check.bound);
      break;
  }
  return text;
}

MessageCheck check_iiwa_command(const iiwa_command_t& msg, int num_joints) {
  MessageCheck check = check_count("num_joints", msg.num_joints, num_joints);
  if (!check.ok()) return check;
  return check_joint_array("joint_velocity", msg.joint_velocity, num_joints);
}

MessageCheck check_iiwa_status(const iiwa_status_t& msg, int num_joints) {
  MessageCheck check = check_count("num_joints", msg.num_joints, num_joints);
  if (check.ok()) {
    check = check_joint_array("joint_position_measured", msg.joint_position_measured, num_joints);
  }
  if (check.ok()) {
    check = check_joint_array("joint_velocity_estimated", msg.joint_velocity_estimated, num_joints);
  }
  if (check.ok()) {
    check = check_joint_array("joint_velocity_commanded", msg.joint_velocity_commanded, num_joints);
  }
  if (check.ok()) {
    check = check_joint_array("joint_torque_measured", msg.joint_torque_measured, num_joints);
  }
  return check;
}

MessageCheck check_obstacles(const obstacles_t& msg) {
  return check_size("obstacles", msg.obstacles.size(), msg.num_obstacles);
}

MessageCheck check_obstacle(const obstacle_t& obstacle) {
  MessageCheck check = check_enum("action", obstacle.action, obstacle_t::REMOVE_ALL);
  if (check.ok() && obstacle.action != obstacle_t::REMOVE_ALL) {
    check = check_non_negative("id", obstacle.id);  // negative ids: the configured obstacles
  }
  if (!check.ok() || obstacle.action != obstacle_t::ADD_OR_UPDATE) return check;
  check = check_enum("field", obstacle.field, obstacle_t::FIELD_MODULATION);
  if (check.ok()) check = check_enum("shape", obstacle.shape, obstacle_t::SHAPE_PLANE);
  if (check.ok()) check = check_finite("position", obstacle.position, 3);
  if (check.ok()) check = check_finite("velocity", obstacle.velocity, 3);
  if (check.ok()) check = check_non_negative("radius", obstacle.radius);
  if (check.ok()) check = check_shape(obstacle);
  if (check.ok()) check = check_semi_axes(obstacle);
  if (check.ok()) check = check_non_negative("lifetime", obstacle.lifetime);
  if (check.ok()) check = check_gain("lambda_", obstacle.lambda_);
  if (check.ok()) check = check_gain("beta", obstacle.beta);
  if (check.ok()) check = check_gain("eta", obstacle.eta);
  if (check.ok()) check = check_gain("influence", obstacle.influence);
  return check;
}

MessageCheck check_planner_goal(const planner_goal_t& msg) {
  MessageCheck check = check_enum("command", msg.command, planner_goal_t::AMPLITUDE);
  if (!check.ok()) return check;
  if (msg.command == planner_goal_t::AMPLITUDE) {
    if (!std::isfinite(msg.amplitude))
      return fault(MessageFault::kNonFinite, "amplitude", -1, msg.amplitude);
    if (msg.amplitude < 0.0) return fault(MessageFault::kNegative, "amplitude", -1, msg.amplitude);
    if (msg.amplitude > kMaxGoalAmplitude) {
      return fault(MessageFault::kAboveBound, "amplitude", -1, msg.amplitude, kMaxGoalAmplitude);
    }
  }
  if (msg.command != planner_goal_t::GOAL) return {};
  check = check_finite("position", msg.position, 3);
  if (!check.ok() || !msg.has_orientation) return check;
  check = check_finite("orientation", msg.orientation, 4);
  if (!check.ok()) return check;
  const double norm =
      std::sqrt(msg.orientation[0] * msg.orientation[0] + msg.orientation[1] * msg.orientation[1] +
                msg.orientation[2] * msg.orientation[2] + msg.orientation[3] * msg.orientation[3]);
  if (norm < kMinQuaternionNorm) {
    return fault(MessageFault::kZeroNorm, "orientation", -1, norm, kMinQuaternionNorm);
  }
  return {};
}

namespace {

MessageCheck undecodable(const char* type) {
  MessageCheck check;
  check.fault = MessageFault::kUndecodable;
  check.field = type;
  return check;
}

}  // namespace

MessageCheck receive_iiwa_status(const void* data, int size, int num_joints, iiwa_status_t& msg) {
  if (!decode_message(msg, data, size)) return undecodable("iiwa_status_t");
  return check_iiwa_status(msg, num_joints);
}

MessageCheck receive_iiwa_command(const void* data, int size, int num_joints, iiwa_command_t& msg) {
  if (!decode_message(msg, data, size)) return undecodable("iiwa_command_t");
  return check_iiwa_command(msg, num_joints);
}

MessageCheck receive_obstacles(const void* data, int size, obstacles_t& msg) {
  if (!decode_message(msg, data, size)) return undecodable("obstacles_t");
  return check_obstacles(msg);
}

MessageCheck receive_planner_goal(const void* data, int size, planner_goal_t& msg) {
  if (!decode_message(msg, data, size)) return undecodable("planner_goal_t");
  return check_planner_goal(msg);
}

MessageCheck check_drake_iiwa_status(const ::drake::lcmt_iiwa_status& msg, int num_joints) {
  MessageCheck check = check_count("num_joints", msg.num_joints, num_joints);
  if (check.ok()) {
    check = check_joint_array("joint_position_measured", msg.joint_position_measured, num_joints);
  }
  if (check.ok()) {
    check = check_joint_array("joint_velocity_estimated", msg.joint_velocity_estimated, num_joints);
  }
  const struct {
    const char* field;
    const std::vector<double>& values;
  } others[] = {{"joint_position_commanded", msg.joint_position_commanded},
                {"joint_position_ipo", msg.joint_position_ipo},
                {"joint_torque_measured", msg.joint_torque_measured},
                {"joint_torque_commanded", msg.joint_torque_commanded},
                {"joint_torque_external", msg.joint_torque_external}};
  for (const auto& other : others) {
    if (check.ok()) check = check_size(other.field, other.values.size(), num_joints);
  }
  return check;
}

MessageCheck check_drake_iiwa_command(const ::drake::lcmt_iiwa_command& msg, int num_joints) {
  MessageCheck check = check_count("num_joints", msg.num_joints, num_joints);
  if (check.ok()) check = check_joint_array("joint_position", msg.joint_position, num_joints);
  if (!check.ok() || msg.num_torques == 0) return check;
  check = check_count("num_torques", msg.num_torques, num_joints);
  if (check.ok()) check = check_joint_array("joint_torque", msg.joint_torque, num_joints);
  return check;
}

MessageCheck receive_drake_iiwa_status(const void* data, int size, int num_joints,
                                       ::drake::lcmt_iiwa_status& msg) {
  if (!decode_message(msg, data, size)) return undecodable("drake.lcmt_iiwa_status");
  return check_drake_iiwa_status(msg, num_joints);
}

MessageCheck receive_drake_iiwa_command(const void* data, int size, int num_joints,
                                        ::drake::lcmt_iiwa_command& msg) {
  if (!decode_message(msg, data, size)) return undecodable("drake.lcmt_iiwa_command");
  return check_drake_iiwa_command(msg, num_joints);
}

namespace {

template <class Message>
bool has_fingerprint(const void* data, int size) {
  if (size < 8) return false;
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  std::uint64_t hash = 0;
  for (int i = 0; i < 8; ++i) hash = (hash << 8) | bytes[i];
  return hash == static_cast<std::uint64_t>(Message::getHash());
}

}  // namespace

const char* lcm_type_by_fingerprint(const void* data, int size) {
  if (has_fingerprint<iiwa_status_t>(data, size)) return "dmpfield.iiwa_status_t";
  if (has_fingerprint<iiwa_command_t>(data, size)) return "dmpfield.iiwa_command_t";
  if (has_fingerprint<obstacles_t>(data, size)) return "dmpfield.obstacles_t";
  if (has_fingerprint<planner_goal_t>(data, size)) return "dmpfield.planner_goal_t";
  if (has_fingerprint<planner_state_t>(data, size)) return "dmpfield.planner_state_t";
  if (has_fingerprint<::drake::lcmt_iiwa_status>(data, size)) return "drake.lcmt_iiwa_status";
  if (has_fingerprint<::drake::lcmt_iiwa_command>(data, size)) return "drake.lcmt_iiwa_command";
  return nullptr;
}

std::string describe_received(const MessageCheck& check, const void* data, int size) {
  std::string text = describe(check);
  if (check.fault != MessageFault::kUndecodable) return text;
  const char* type = lcm_type_by_fingerprint(data, size);
  if (type == nullptr) return text + ": its fingerprint is of no known type";
  const std::string found = type;
  const std::string expected = check.field;
  if (found.size() >= expected.size() &&
      found.compare(found.size() - expected.size(), expected.size(), expected) == 0) {
    return text + ": a malformed " + found + " message";
  }
  text += ": it is a " + found + " message (by its fingerprint)";
  const bool expected_drake = expected.rfind("drake.", 0) == 0;
  const bool found_drake = found.rfind("drake.", 0) == 0;
  if (expected_drake != found_drake) {
    text += "; a process speaking the other protocol (" +
            std::string(found_drake ? "drake" : "dmpfield") + ") publishes on this channel";
  }
  return text;
}

}  // namespace dmpfield::nodes
