// SPDX-License-Identifier: BSD-3-Clause
// ArmSimulator (arm_simulator.hpp): the obstacles (the overlap rule, placement), the arm-obstacle
// contacts of a step and the clearances.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/link_capsule.hpp"
#include "sim/arm_simulator.hpp"
#include "sim/ode_support.hpp"

namespace dmpfield::sim {

namespace {

std::string text(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", v);
  return buffer;
}

// True when the obstacle is within the simulator's bounds, or has values that ObstacleSet's own
// checks refuse (a wrong dimension, a non-finite entry). No allocation.
bool within_bounds(const Obstacle& o) {
  if (o.position.size() != 3) return true;  // ObstacleSet refuses it
  const double size = ArmSimulator::kMaxObstacleRadius;
  if (o.radius > size || o.position.norm() > ArmSimulator::kMaxObstacleDistance ||
      o.velocity.norm() > ArmSimulator::kMaxObstacleSpeed) {
    return false;
  }
  if (o.shape == ShapeKind::kBox) return !(o.half_extents.array() > size).any();
  if (o.shape == ShapeKind::kCapsule) return !(o.half_length > size);
  return true;
}

// The obstacle's solid, or a default (a point at the origin) for an obstacle ObstacleSet refuses
// for its dimension.
Shape solid(const Obstacle& o) { return o.position.size() == 3 ? obstacle_shape(o) : Shape{}; }

// The first chain frame a joint moves: the base's capsules (frames before it) count only against
// spheres (arm_overlap's rule).
int first_capsule_frame(const SerialChain& chain, ShapeKind kind) {
  return kind == ShapeKind::kSphere || chain.num_joints() == 0 ? 0 : chain.joint_frame(0);
}

}  // namespace

std::string ArmSimulator::outside_bounds(const Shape& shape, double speed) {
  if (shape.radius > kMaxObstacleRadius) {
    return "radius = " + text(shape.radius) + " m, expected <= " + text(kMaxObstacleRadius) + " m";
  }
  if (shape.kind == ShapeKind::kBox && (shape.half_extents.array() > kMaxObstacleRadius).any()) {
    const Eigen::Vector3d& h = shape.half_extents;
    return "half_extents = [" + text(h.x()) + ", " + text(h.y()) + ", " + text(h.z()) +
           "] m, expected each <= " + text(kMaxObstacleRadius) + " m";
  }
  if (shape.kind == ShapeKind::kCapsule && shape.half_length > kMaxObstacleRadius) {
    return "half_length = " + text(shape.half_length) +
           " m, expected <= " + text(kMaxObstacleRadius) + " m";
  }
  if (shape.centre.norm() > kMaxObstacleDistance) {
    return std::string(shape.kind == ShapeKind::kPlane ? "the plane's point" : "position") +
           " at " + text(shape.centre.norm()) +
           " m from the base, expected <= " + text(kMaxObstacleDistance) + " m";
  }
  if (speed > kMaxObstacleSpeed) {
    return "speed = " + text(speed) + " m/s, expected <= " + text(kMaxObstacleSpeed) + " m/s";
  }
  return {};
}

void ArmSimulator::add_permanent_obstacle(const Obstacle& obstacle) {
  if (obstacle.position.size() == 3 && obstacle.position.allFinite() &&
      obstacle.velocity.size() == 3 && obstacle.velocity.allFinite()) {
    const std::string outside = outside_bounds(solid(obstacle), obstacle.velocity.norm());
    if (!outside.empty()) {
      throw std::invalid_argument(std::string("simulator obstacle (") + to_string(obstacle.shape) +
                                  "): " + outside);
    }
  }
  obstacles_.add_permanent(obstacle);
  state_.num_obstacles = obstacles_.size();
}

ObstacleUpdate ArmSimulator::add_or_update_obstacle(int id, const Obstacle& obstacle,
                                                    double lifetime, double now) {
  if (!within_bounds(obstacle)) return ObstacleUpdate::kInvalid;  // allocates nothing
  if (obstacle.position.size() == 3) {
    // The overlap rule (arm_overlap.hpp, shared with the planner), on the capsules at the
    // measured pose (chain_data_ holds that pose's kinematics only after update_clearances with
    // obstacles: compute it here). An invalid solid overlaps nothing; ObstacleSet refuses it.
    forward_kinematics(model_.chain, chain_data_, state_.q);
    const ArmOverlap overlap = arm_overlap(model_.chain, chain_data_, obstacle_shape(obstacle));
    if (overlap.overlaps()) {
      overlap_ = overlap;
      return ObstacleUpdate::kOverlaps;
    }
  }
  const ObstacleUpdate update = obstacles_.update(id, obstacle, lifetime, now);
  state_.num_obstacles = obstacles_.size();
  return update;
}

std::string ArmSimulator::refusal(ObstacleUpdate update) const {
  if (update != ObstacleUpdate::kOverlaps) return to_string(update);
  return describe(model_.chain, overlap_);
}

bool ArmSimulator::remove_obstacle(int id) {
  const bool removed = obstacles_.remove(id) == ObstacleUpdate::kRemoved;
  state_.num_obstacles = obstacles_.size();
  return removed;
}

void ArmSimulator::remove_all_obstacles() {
  obstacles_.remove_all_live();
  state_.num_obstacles = obstacles_.size();
}

void ArmSimulator::place_obstacles(double now) {
  for (int slot = 0; slot < ObstacleSet::kCapacity; ++slot) {
    SlotGeoms& geoms = obstacle_geoms_[slot];
    const int previous = slot_kinds_[slot];
    if (!obstacles_.active(slot)) {
      if (previous >= 0) dGeomDisable(geoms[previous]);
      slot_kinds_[slot] = -1;
      continue;
    }
    const Obstacle obstacle = obstacles_.at(slot, now);
    const int kind = static_cast<int>(obstacle.shape);  // valid: ObstacleSet checked it
    if (previous >= 0 && previous != kind) dGeomDisable(geoms[previous]);
    if (kind < 0 || kind >= kShapeKinds) {
      slot_kinds_[slot] = -1;
      continue;
    }
    place_shape_geom(geoms[kind], obstacle_shape(obstacle), &obstacle_boxes_[slot]);
    dGeomEnable(geoms[kind]);
    slot_kinds_[slot] = kind;
  }
}

void ArmSimulator::near_callback(void* data, dGeomID o1, dGeomID o2) {
  auto* self = static_cast<ArmSimulator*>(data);
  if (dGeomGetSpace(o1) == self->arm_space_) {
    self->collide(o1, o2);
  } else {
    self->collide(o2, o1);
  }
}

void ArmSimulator::collide(dGeomID arm_geom, dGeomID obstacle_geom) {
  const dBodyID body = dGeomGetBody(arm_geom);
  const int obstacle_class = dGeomGetClass(obstacle_geom);
  // The base (no body: fixed to the world) stands on a table or against a wall: its contacts with
  // any shape other than a sphere are not counted (arm_overlap's rule; it has nothing to push).
  if (body == nullptr && obstacle_class != dSphereClass) return;
  const int count =
      dCollide(arm_geom, obstacle_geom, kMaxContactPoints, &contacts_[0].geom, sizeof(dContact));
  if (count == 0) return;
  ++state_.num_contacts;
  int link = 0;  // the base's geometries have no body
  for (int j = 0; j < num_joints_; ++j) {
    if (bodies_[j] == body) link = j + 1;
  }
  state_.contact_links |= std::int32_t{1} << link;
  if (!parameters_.collision_response || body == nullptr) return;
  for (int i = 0; i < count; ++i) {
    dContactGeom& geom = contacts_[i].geom;
    if (!std::isfinite(geom.normal[0] + geom.normal[1] + geom.normal[2] + geom.depth)) {
      // ODE's cylinder-sphere test gives a NaN normal when the sphere's centre lies on the
      // cylinder's axis: push along the line from the obstacle's centre to the shape's centre
      // (a plane, which has no position: along its normal).
      Eigen::Vector3d n;
      if (obstacle_class == dPlaneClass) {
        dVector4 plane;
        dGeomPlaneGetParams(obstacle_geom, plane);
        n = to_eigen(plane);
      } else {
        n = to_eigen(dGeomGetPosition(arm_geom)) - to_eigen(dGeomGetPosition(obstacle_geom));
      }
      n = n.norm() > 1e-9 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::UnitZ();
      for (int k = 0; k < 3; ++k) geom.normal[k] = n(k);
      if (!std::isfinite(geom.depth)) geom.depth = 0.0;
    }
    contacts_[i].surface = dSurfaceParameters{};
    contacts_[i].surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    contacts_[i].surface.mu = parameters_.contact_friction;
    contacts_[i].surface.soft_erp = contact_erp_;
    contacts_[i].surface.soft_cfm = contact_cfm_;
    const dJointID contact = dJointCreateContact(world_, contact_group_, &contacts_[i]);
    dJointAttach(contact, body, nullptr);
  }
}

void ArmSimulator::update_clearances(double t) {
  state_.tip_clearance = INFINITY;
  state_.arm_clearance = INFINITY;
  if (obstacles_.size() == 0) return;
  const SerialChain& chain = model_.chain;
  forward_kinematics(chain, chain_data_, state_.q);
  const Eigen::Vector3d p_tip = frame_pose(chain_data_, chain.tip_frame()).translation();
  for (int slot = 0; slot < ObstacleSet::kCapacity; ++slot) {
    if (!obstacles_.active(slot)) continue;
    const Shape shape = obstacle_shape(obstacles_.at(slot, t));
    state_.tip_clearance = std::min(state_.tip_clearance, surface_distance(shape, p_tip).distance);
    const int first_frame = first_capsule_frame(chain, shape.kind);
    for (const LinkCapsule& capsule : chain.capsules()) {
      if (capsule.frame < first_frame) continue;
      const Eigen::Isometry3d& X_WL = frame_pose(chain_data_, capsule.frame);
      state_.arm_clearance =
          std::min(state_.arm_clearance,
                   capsule_shape_contact(X_WL * capsule.a, X_WL * capsule.b, capsule.radius, shape)
                       .distance);
    }
  }
}

}  // namespace dmpfield::sim
