// SPDX-License-Identifier: BSD-3-Clause
// ArmSimulator (arm_simulator.hpp): the ODE world (bodies, hinges, collision shapes, the
// obstacles' geoms of every shape and the fixtures) and the bodies' placement at a joint
// configuration.
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "sim/arm_simulator.hpp"
#include "sim/ode_support.hpp"

namespace dmpfield::sim {
namespace {

constexpr double kSurfaceLayer = 1e-3;  // m, ODE's allowed contact penetration
constexpr int kQuickStepIterations = 50;

dGeomID create_geom(dSpaceID space, const CollisionShape& shape) {
  switch (shape.type) {
    case ShapeType::kSphere:
      return dCreateSphere(space, shape.radius);
    case ShapeType::kBox:
      return dCreateBox(space, shape.size.x(), shape.size.y(), shape.size.z());
    case ShapeType::kCylinder:
      return dCreateCylinder(space, shape.radius, shape.length);
  }
  return nullptr;
}

}  // namespace

void ConvexBox::set(const Eigen::Vector3d& half_extents) {
  for (int i = 0; i < 8; ++i) {
    for (int k = 0; k < 3; ++k) points[3 * i + k] = ((i >> k) & 1 ? 1.0 : -1.0) * half_extents[k];
  }
  for (int face = 0; face < 6; ++face) {  // +x, -x, +y, -y, +z, -z
    const int k = face / 2;
    for (int j = 0; j < 3; ++j) planes[4 * face + j] = j == k ? (face % 2 ? -1.0 : 1.0) : 0.0;
    planes[4 * face + 3] = half_extents[k];
  }
  // Each face: its 4 points counter-clockwise seen from outside, in the order of the planes.
  static constexpr unsigned kFaces[6 * 5] = {4, 1, 3, 7, 5, 4, 0, 4, 6, 2, 4, 2, 6, 7, 3,
                                             4, 0, 1, 5, 4, 4, 4, 5, 7, 6, 4, 0, 2, 3, 1};
  for (int i = 0; i < 6 * 5; ++i) polygons[i] = kFaces[i];
}

dGeomID create_shape_geom(dSpaceID space, ShapeKind kind, ConvexBox* box) {
  dGeomID geom = nullptr;
  switch (kind) {
    case ShapeKind::kSphere:
      geom = dCreateSphere(space, 1.0);
      break;
    case ShapeKind::kBox:
      box->set(Eigen::Vector3d::Constant(0.5));
      geom = dCreateConvex(space, box->planes, 6, box->points, 8, box->polygons);
      break;
    case ShapeKind::kCapsule:
      geom = dCreateCapsule(space, 1.0, 1.0);
      break;
    case ShapeKind::kPlane:
      geom = dCreatePlane(space, 0.0, 0.0, 1.0, 0.0);
      break;
  }
  dGeomDisable(geom);
  return geom;
}

void place_shape_geom(dGeomID geom, const Shape& shape, ConvexBox* box) {
  const Eigen::Vector3d& c = shape.centre;
  switch (shape.kind) {
    case ShapeKind::kSphere:
      dGeomSphereSetRadius(geom, shape.radius);
      break;
    case ShapeKind::kBox:
      // A rounded box (radius > 0) as the box around it, half-extents + radius: conservative, by
      // up to (sqrt(3) - 1) radius at its corners and (sqrt(2) - 1) radius along its edges.
      box->set((shape.half_extents.array() + shape.radius).matrix());
      break;
    case ShapeKind::kCapsule:
      dGeomCapsuleSetParams(geom, shape.radius, 2.0 * shape.half_length);
      break;
    case ShapeKind::kPlane: {
      // ODE's plane n . x = d bounds the half-space n . x <= d; planes are not placeable, so a
      // moving plane moves by its d.
      const Eigen::Vector3d& n = shape.normal;
      dGeomPlaneSetParams(geom, n.x(), n.y(), n.z(), n.dot(c) + shape.radius);
      return;
    }
  }
  dGeomSetPosition(geom, c.x(), c.y(), c.z());
  if (shape.kind != ShapeKind::kSphere) {
    dMatrix3 R;
    to_ode(shape.rotation, R);
    dGeomSetRotation(geom, R);
  }
}

void ArmSimulator::build_world(const Eigen::VectorXd& q) {
  const SerialChain& chain = model_.chain;
  const int n = num_joints_;
  world_ = dWorldCreate();
  dWorldSetGravity(world_, 0.0, 0.0, -kGravity);
  dWorldSetContactSurfaceLayer(world_, kSurfaceLayer);
  dWorldSetContactMaxCorrectingVel(world_, kMaxCorrectingVelocity);
  dWorldSetQuickStepNumIterations(world_, kQuickStepIterations);
  arm_space_ = dSimpleSpaceCreate(nullptr);
  obstacle_space_ = dSimpleSpaceCreate(nullptr);
  contact_group_ = dJointGroupCreate(0);

  // Bodies and hinges are built at q = 0, which makes q = 0 the hinges' zero angle.
  forward_kinematics(chain, chain_data_, Eigen::VectorXd::Zero(n));
  dMatrix3 R;
  for (const CollisionShape& shape : model_.bodies[0].shapes) {
    const Eigen::Isometry3d X_WS = frame_pose(chain_data_, model_.bodies[0].frame) * shape.X_LS;
    const dGeomID geom = create_geom(arm_space_, shape);
    dGeomSetPosition(geom, X_WS.translation().x(), X_WS.translation().y(), X_WS.translation().z());
    to_ode(X_WS.linear(), R);
    dGeomSetRotation(geom, R);
  }
  for (int j = 0; j < n; ++j) {
    const ArmBody& arm_body = model_.bodies[j + 1];
    const dBodyID body = dBodyCreate(world_);
    dMass mass;
    const Eigen::Matrix3d& I = arm_body.I_Cm;
    dMassSetParameters(&mass, arm_body.mass, 0.0, 0.0, 0.0, I(0, 0), I(1, 1), I(2, 2), I(0, 1),
                       I(0, 2), I(1, 2));
    dBodySetMass(body, &mass);
    for (const CollisionShape& shape : arm_body.shapes) {
      const dGeomID geom = create_geom(arm_space_, shape);
      dGeomSetBody(geom, body);
      const Eigen::Vector3d p_CmS = shape.X_LS.translation() - arm_body.p_LCm;
      dGeomSetOffsetPosition(geom, p_CmS.x(), p_CmS.y(), p_CmS.z());
      to_ode(shape.X_LS.linear(), R);
      dGeomSetOffsetRotation(geom, R);
    }
    bodies_[j] = body;
  }
  place_bodies(Eigen::VectorXd::Zero(n));
  for (int j = 0; j < n; ++j) {
    const Eigen::Isometry3d& X_WF = frame_pose(chain_data_, chain.joint_frame(j));
    const Eigen::Vector3d axis_W = X_WF.linear() * chain.joint_axis(j);
    const dJointID hinge = dJointCreateHinge(world_, nullptr);
    dJointAttach(hinge, bodies_[j], j > 0 ? bodies_[j - 1] : nullptr);
    dJointSetHingeAnchor(hinge, X_WF.translation().x(), X_WF.translation().y(),
                         X_WF.translation().z());
    dJointSetHingeAxis(hinge, axis_W.x(), axis_W.y(), axis_W.z());
    dJointSetHingeParam(hinge, dParamLoStop, chain.limits(j).lower);
    dJointSetHingeParam(hinge, dParamHiStop, chain.limits(j).upper);
    dJointSetHingeParam(hinge, dParamFMax, chain.limits(j).effort);
    dJointSetHingeParam(hinge, dParamVel, 0.0);
    feedback_[j] = dJointFeedback{};
    dJointSetFeedback(hinge, &feedback_[j]);
    joints_[j] = hinge;
  }
  place_bodies(q);

  // Every slot holds a disabled geom of each shape; place_obstacles enables the one of the
  // slot's obstacle, so that an update to another shape replaces the slot's geom without
  // allocating.
  for (int slot = 0; slot < ObstacleSet::kCapacity; ++slot) {
    for (int k = 0; k < kShapeKinds; ++k) {
      obstacle_geoms_[slot][k] =
          create_shape_geom(obstacle_space_, static_cast<ShapeKind>(k), &obstacle_boxes_[slot]);
    }
  }
  slot_kinds_.fill(-1);
  for (std::size_t i = 0; i < parameters_.fixtures.size(); ++i) {
    const Shape& fixture = parameters_.fixtures[i];
    const dGeomID geom = create_shape_geom(obstacle_space_, fixture.kind, &fixture_boxes_[i]);
    place_shape_geom(geom, fixture, &fixture_boxes_[i]);
    dGeomEnable(geom);
    fixture_geoms_[i] = geom;
  }
}

void ArmSimulator::destroy_world() {
  dJointGroupDestroy(contact_group_);
  dSpaceDestroy(obstacle_space_);
  dSpaceDestroy(arm_space_);
  dWorldDestroy(world_);
}

void ArmSimulator::place_bodies(const Eigen::VectorXd& q, const Eigen::VectorXd* qd) {
  const SerialChain& chain = model_.chain;
  forward_kinematics(chain, chain_data_, q);
  dMatrix3 R;
  for (int j = 0; j < num_joints_; ++j) {
    const ArmBody& arm_body = model_.bodies[j + 1];
    const Eigen::Isometry3d& X_WL = frame_pose(chain_data_, arm_body.frame);
    const Eigen::Vector3d p_WCm = X_WL * arm_body.p_LCm;
    dBodySetPosition(bodies_[j], p_WCm.x(), p_WCm.y(), p_WCm.z());
    to_ode(X_WL.linear(), R);
    dBodySetRotation(bodies_[j], R);
    // Body j turns with every joint i <= j: w = sum a_i qd_i, v = sum a_i x (p_WCm - p_i) qd_i.
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int i = 0; qd != nullptr && i <= j; ++i) {
      const Eigen::Isometry3d& X_WF = frame_pose(chain_data_, chain.joint_frame(i));
      const Eigen::Vector3d axis_W = X_WF.linear() * chain.joint_axis(i);
      w += axis_W * (*qd)(i);
      v += axis_W.cross(p_WCm - X_WF.translation()) * (*qd)(i);
    }
    dBodySetLinearVel(bodies_[j], v.x(), v.y(), v.z());
    dBodySetAngularVel(bodies_[j], w.x(), w.y(), w.z());
  }
}

}  // namespace dmpfield::sim
