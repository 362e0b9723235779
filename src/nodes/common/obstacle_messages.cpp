// SPDX-License-Identifier: BSD-3-Clause
#include "common/obstacle_messages.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace dmpfield::nodes {
namespace {

// A positive finite gain from a message, or the default (NaN or <= 0 select it).
double gain_or(double value, double fallback) {
  return std::isfinite(value) && value > 0.0 ? value : fallback;
}

}  // namespace

const char* to_string(ObstacleRefusal refusal) {
  static const char* const kNames[] = {DMPFIELD_OBSTACLE_REFUSAL_NAMES};
  static_assert(sizeof(kNames) / sizeof(kNames[0]) ==
                static_cast<std::size_t>(ObstacleRefusal::kCount));
  const int i = static_cast<int>(refusal);
  return i >= 0 && i < static_cast<int>(ObstacleRefusal::kCount) ? kNames[i] : "unknown";
}

std::int64_t unix_utime_now() {
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1000000 + now.tv_nsec / 1000;
}

MessageCheck obstacles_age(const obstacles_t& msg, std::int64_t receipt_utime, double& age) {
  age = 0.0;
  if (msg.utime == 0) return {};
  const double seconds = static_cast<double>(receipt_utime - msg.utime) * 1e-6;
  MessageCheck check;
  check.field = "utime";
  check.value = seconds;
  if (seconds > kMaxObstacleAge) {
    check.fault = MessageFault::kStale;
    check.bound = kMaxObstacleAge;
    return check;
  }
  if (seconds < -kMaxObstacleClockSkew) {
    check.fault = MessageFault::kFuture;
    check.bound = kMaxObstacleClockSkew;
    return check;
  }
  age = std::max(seconds, 0.0);
  return {};
}

MessageCheck check_obstacle_bounds(const obstacle_t& entry, const ObstacleBounds& bounds) {
  MessageCheck check;
  if (entry.radius > bounds.max_radius) {
    check.fault = MessageFault::kAboveBound;
    check.field = "radius";
    check.value = entry.radius;
    check.bound = bounds.max_radius;
    return check;
  }
  // An ellipsoid's largest semi-axis is its enclosing sphere's radius: the same bound.
  for (int i = 0; i < 3; ++i) {
    if (entry.semi_axes[i] > bounds.max_radius) {
      check.fault = MessageFault::kAboveBound;
      check.field = "semi_axes";
      check.index = i;
      check.value = entry.semi_axes[i];
      check.bound = bounds.max_radius;
      return check;
    }
  }
  // A box's or capsule's farthest point from its centre (obstacle_bounds.hpp); a plane is a
  // half-space, unbounded by nature: its point and its offset radius are bounded instead.
  if (entry.shape == obstacle_t::SHAPE_BOX || entry.shape == obstacle_t::SHAPE_CAPSULE) {
    const double extent = largest_extent(
        shape_of_code(entry.shape).value_or(ShapeKind::kSphere),
        Eigen::Vector3d(entry.half_extents[0], entry.half_extents[1], entry.half_extents[2]),
        entry.half_length, entry.radius);
    if (!(extent <= bounds.max_radius)) {
      check.fault = MessageFault::kAboveBound;
      check.field =
          entry.shape == obstacle_t::SHAPE_BOX ? "|half_extents| + radius" : "half_length + radius";
      check.value = extent;
      check.bound = bounds.max_radius;
      return check;
    }
  }
  for (int i = 0; i < 3; ++i) {
    const double p = entry.position[i];
    if (p < bounds.workspace.min[i] || p > bounds.workspace.max[i]) {
      check.fault = MessageFault::kOutsideBox;
      check.field = "position";
      check.index = i;
      check.value = p;
      check.bound = p < bounds.workspace.min[i] ? bounds.workspace.min[i] : bounds.workspace.max[i];
      return check;
    }
  }
  const double speed = Eigen::Map<const Eigen::Vector3d>(entry.velocity).norm();
  if (speed > bounds.max_speed) {
    check.fault = MessageFault::kAboveBound;
    check.field = "|velocity|";
    check.value = speed;
    check.bound = bounds.max_speed;
  }
  return check;
}

Obstacle obstacle_from_entry(const obstacle_t& entry, const Obstacle& defaults, double age) {
  Obstacle obstacle = defaults;
  obstacle.velocity = Eigen::Vector3d(entry.velocity[0], entry.velocity[1], entry.velocity[2]);
  obstacle.position = Eigen::Vector3d(entry.position[0], entry.position[1], entry.position[2]) +
                      age * obstacle.velocity;
  obstacle.radius = entry.radius;
  if (const std::optional<FieldType> field = field_of_code(entry.field)) obstacle.field = *field;
  obstacle.semi_axes.resize(0);
  if (entry.semi_axes[0] > 0.0) {
    // An ellipsoid (check_obstacle: all three > 0, FIELD_VOLUMETRIC). The sphere-only consumers
    // (the arm's capsules, iiwa-sim's ODE sphere) get its enclosing sphere.
    obstacle.semi_axes =
        Eigen::Vector3d(entry.semi_axes[0], entry.semi_axes[1], entry.semi_axes[2]);
    obstacle.radius = std::max(entry.radius, obstacle.semi_axes.maxCoeff());
  }
  obstacle.shape = shape_of_code(entry.shape).value_or(ShapeKind::kSphere);
  obstacle.rotation = Eigen::Matrix3d::Identity();
  obstacle.half_extents = Eigen::Vector3d::Zero();
  obstacle.half_length = 0.0;
  obstacle.normal = Eigen::Vector3d::UnitZ();
  if (obstacle.shape == ShapeKind::kBox || obstacle.shape == ShapeKind::kCapsule) {
    const double* q = entry.orientation;
    if (q[0] != 0.0 || q[1] != 0.0 || q[2] != 0.0 || q[3] != 0.0) {
      obstacle.rotation =
          Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    }
  }
  if (obstacle.shape == ShapeKind::kBox) {
    obstacle.half_extents =
        Eigen::Vector3d(entry.half_extents[0], entry.half_extents[1], entry.half_extents[2]);
  } else if (obstacle.shape == ShapeKind::kCapsule) {
    obstacle.half_length = entry.half_length;
  } else if (obstacle.shape == ShapeKind::kPlane) {
    obstacle.normal =
        Eigen::Vector3d(entry.normal[0], entry.normal[1], entry.normal[2]).normalized();
  }
  obstacle.lambda = gain_or(entry.lambda_, obstacle.lambda);
  obstacle.beta = gain_or(entry.beta, obstacle.beta);
  obstacle.eta = gain_or(entry.eta, obstacle.eta);
  obstacle.influence = gain_or(entry.influence, obstacle.influence);
  return obstacle;
}

std::optional<ShapeKind> shape_of_code(int code) {
  switch (code) {
    case obstacle_t::SHAPE_SPHERE:
      return ShapeKind::kSphere;
    case obstacle_t::SHAPE_BOX:
      return ShapeKind::kBox;
    case obstacle_t::SHAPE_CAPSULE:
      return ShapeKind::kCapsule;
    case obstacle_t::SHAPE_PLANE:
      return ShapeKind::kPlane;
    default:
      return std::nullopt;
  }
}

std::int8_t code_of_shape(ShapeKind shape) {
  switch (shape) {
    case ShapeKind::kBox:
      return obstacle_t::SHAPE_BOX;
    case ShapeKind::kCapsule:
      return obstacle_t::SHAPE_CAPSULE;
    case ShapeKind::kPlane:
      return obstacle_t::SHAPE_PLANE;
    case ShapeKind::kSphere:
      break;
  }
  return obstacle_t::SHAPE_SPHERE;
}

std::optional<FieldType> field_of_code(int code) {
  switch (code) {
    case obstacle_t::FIELD_DYNAMIC:
      return FieldType::kDynamic;
    case obstacle_t::FIELD_STATIC:
      return FieldType::kStatic;
    case obstacle_t::FIELD_STEERING:
      return FieldType::kSteering;
    case obstacle_t::FIELD_VOLUMETRIC:
      return FieldType::kVolumetric;
    case obstacle_t::FIELD_MODULATION:
      return FieldType::kModulation;
    default:
      return std::nullopt;
  }
}

std::int8_t code_of_field(FieldType field) {
  switch (field) {
    case FieldType::kDynamic:
      return obstacle_t::FIELD_DYNAMIC;
    case FieldType::kStatic:
      return obstacle_t::FIELD_STATIC;
    case FieldType::kSteering:
      return obstacle_t::FIELD_STEERING;
    case FieldType::kVolumetric:
      return obstacle_t::FIELD_VOLUMETRIC;
    case FieldType::kModulation:
      return obstacle_t::FIELD_MODULATION;
  }
  return obstacle_t::FIELD_DEFAULT;
}

std::int64_t ObstacleOwners::owner(int id, double now) const {
  for (const Record& r : records_) {
    if (r.id == id && live(r, now)) return r.sender;
  }
  return 0;
}

void ObstacleOwners::record(int id, std::int64_t sender, double lifetime, double now) {
  const double until = lifetime > 0.0 ? now + lifetime : INFINITY;
  Record* free = nullptr;
  for (Record& r : records_) {
    if (r.id == id && live(r, now)) {
      r.sender = sender;
      r.until = until;
      return;
    }
    if (free == nullptr && !live(r, now)) free = &r;
  }
  // Never full: the table holds at most kCapacity live obstacles, each with one live record.
  if (free != nullptr) *free = Record{id, sender, until};
}

void ObstacleOwners::erase(int id) {
  for (Record& r : records_) {
    if (r.id == id) r.sender = 0;
  }
}

std::string entry_name(int index, const obstacle_t& entry) {
  return "entry " + std::to_string(index) + " (id " + std::to_string(entry.id) + "): ";
}

}  // namespace dmpfield::nodes
