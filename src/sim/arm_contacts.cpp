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

// Empty when the obstacle is within the simulator's bounds (arm_simulator.hpp), else why not.
std::string outside_bounds(const Obstacle& o) {
  if (o.position.size() != 3 || !o.position.allFinite() || !o.velocity.allFinite() ||
      !std::isfinite(o.radius)) {
    return {};  // ObstacleSet's own checks name these
  }
  const auto text = [](double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof(buffer), "%.6g", v);
    return std::string(buffer);
  };
  if (o.radius > ArmSimulator::kMaxObstacleRadius) {
    return "radius = " + text(o.radius) +
           " m, expected <= " + text(ArmSimulator::kMaxObstacleRadius) + " m";
  }
  if (o.position.norm() > ArmSimulator::kMaxObstacleDistance) {
    return "position at " + text(o.position.norm()) +
           " m from the base, expected <= " + text(ArmSimulator::kMaxObstacleDistance) + " m";
  }
  if (o.velocity.norm() > ArmSimulator::kMaxObstacleSpeed) {
    return "speed = " + text(o.velocity.norm()) +
           " m/s, expected <= " + text(ArmSimulator::kMaxObstacleSpeed) + " m/s";
  }
  return {};
}

bool within_bounds(const Obstacle& o) {
  return !(o.radius > ArmSimulator::kMaxObstacleRadius) &&
         !(o.position.norm() > ArmSimulator::kMaxObstacleDistance) &&
         !(o.velocity.norm() > ArmSimulator::kMaxObstacleSpeed);
}

}  // namespace

void ArmSimulator::add_permanent_obstacle(const Obstacle& obstacle) {
  const std::string outside = outside_bounds(obstacle);
  if (!outside.empty()) throw std::invalid_argument("simulator obstacle: " + outside);
  obstacles_.add_permanent(obstacle);
  state_.num_obstacles = obstacles_.size();
}

ObstacleUpdate ArmSimulator::add_or_update_obstacle(int id, const Obstacle& obstacle,
                                                    double lifetime, double now) {
  if (!within_bounds(obstacle)) return ObstacleUpdate::kInvalid;  // allocates nothing
  if (obstacle.position.size() == 3 && obstacle.position.allFinite() &&
      std::isfinite(obstacle.radius)) {
    // The overlap rule (arm_overlap.hpp, shared with the planner), on the capsules at the
    // measured pose (chain_data_ holds that pose's kinematics only after update_clearances with
    // obstacles: compute it here).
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
    const dGeomID geom = obstacle_geoms_[slot];
    if (!obstacles_.active(slot)) {
      dGeomDisable(geom);
      continue;
    }
    const Obstacle obstacle = obstacles_.at(slot, now);
    dGeomSphereSetRadius(geom, obstacle.radius);
    dGeomSetPosition(geom, obstacle.position[0], obstacle.position[1], obstacle.position[2]);
    dGeomEnable(geom);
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
  const int count =
      dCollide(arm_geom, obstacle_geom, kMaxContactPoints, &contacts_[0].geom, sizeof(dContact));
  if (count == 0) return;
  ++state_.num_contacts;
  const dBodyID body = dGeomGetBody(arm_geom);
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
      // cylinder's axis: push along the line from the obstacle's centre to the shape's centre.
      Eigen::Vector3d n =
          to_eigen(dGeomGetPosition(arm_geom)) - to_eigen(dGeomGetPosition(obstacle_geom));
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
  forward_kinematics(model_.chain, chain_data_, state_.q);
  const Eigen::Vector3d p_tip = frame_pose(chain_data_, model_.chain.tip_frame()).translation();
  for (int slot = 0; slot < ObstacleSet::kCapacity; ++slot) {
    if (!obstacles_.active(slot)) continue;
    const Obstacle obstacle = obstacles_.at(slot, t);
    const Eigen::Vector3d p_WO = obstacle.position;
    state_.tip_clearance = std::min(state_.tip_clearance, (p_tip - p_WO).norm() - obstacle.radius);
    for (const LinkCapsule& capsule : model_.chain.capsules()) {
      const Eigen::Isometry3d& X_WL = frame_pose(chain_data_, capsule.frame);
      state_.arm_clearance = std::min(state_.arm_clearance,
                                      capsule_sphere_contact(X_WL * capsule.a, X_WL * capsule.b,
                                                             capsule.radius, p_WO, obstacle.radius)
                                          .distance);
    }
  }
}

}  // namespace dmpfield::sim
