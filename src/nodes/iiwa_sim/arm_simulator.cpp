#include "iiwa_sim/arm_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdarg>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/link_capsule.hpp"

namespace dmpfield::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSurfaceLayer = 1e-3;  // m, ODE's allowed contact penetration
constexpr int kQuickStepIterations = 50;

void to_ode(const Eigen::Matrix3d& R, dMatrix3 out) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out[i * 4 + j] = R(i, j);
    out[i * 4 + 3] = 0.0;
  }
}

Eigen::Vector3d to_eigen(const dReal* v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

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

void validate(const ArmModel& model, const SimParameters& p) {
  const SerialChain& chain = model.chain;
  if (!(p.dt > 0.0)) throw std::invalid_argument("dt = " + number(p.dt) + ", expected > 0");
  if (!(p.watchdog_timeout > 0.0)) {
    throw std::invalid_argument("watchdog_timeout = " + number(p.watchdog_timeout) +
                                ", expected > 0");
  }
  if (!(p.contact_stiffness > 0.0)) {
    throw std::invalid_argument("contact_stiffness = " + number(p.contact_stiffness) +
                                ", expected > 0");
  }
  if (!(p.contact_damping >= 0.0)) {
    throw std::invalid_argument("contact_damping = " + number(p.contact_damping) +
                                ", expected >= 0");
  }
  if (!(p.contact_friction >= 0.0)) {
    throw std::invalid_argument("contact_friction = " + number(p.contact_friction) +
                                ", expected >= 0");
  }
  if (p.initial_q.size() != chain.num_joints()) {
    throw std::invalid_argument("initial_q has " + std::to_string(p.initial_q.size()) +
                                " entries, expected " + std::to_string(chain.num_joints()) +
                                " (the joints of " + model.source + ")");
  }
  for (int j = 0; j < chain.num_joints(); ++j) {
    const JointLimits& limits = chain.limits(j);
    if (!(limits.lower > -kPi && limits.upper < kPi)) {
      throw std::invalid_argument(model.source + ": joint " + chain.joint_names()[j] + " limits [" +
                                  number(limits.lower) + ", " + number(limits.upper) +
                                  "], expected inside (-pi, pi) for the ODE hinge stops");
    }
    const double q = p.initial_q(j);
    if (!(q >= limits.lower && q <= limits.upper)) {
      throw std::invalid_argument("initial_q[" + std::to_string(j) + "] = " + number(q) +
                                  ", expected within the limits [" + number(limits.lower) + ", " +
                                  number(limits.upper) + "] of " + chain.joint_names()[j]);
    }
  }
}

// ODE's error reporting. Its error and debug handlers must not return (ODE aborts after them), so
// during step() they longjmp to ArmSimulator::advance's setjmp; outside a step (never seen: only
// step() handles input) they print and abort as ODE would. Handlers are process-wide; the jump
// target is per thread.
struct OdeTrap {
  std::jmp_buf* target = nullptr;
  char text[256] = {};
  std::int64_t messages = 0;
};

OdeTrap& ode_trap() {
  thread_local OdeTrap trap;
  return trap;
}

[[noreturn]] void on_ode_failure(const char* kind, int errnum, const char* format, va_list ap) {
  OdeTrap& trap = ode_trap();
  const int n = std::snprintf(trap.text, sizeof(trap.text), "ODE %s %d: ", kind, errnum);
  std::vsnprintf(trap.text + n, sizeof(trap.text) - static_cast<std::size_t>(n), format, ap);
  if (trap.target != nullptr) std::longjmp(*trap.target, 1);
  std::fprintf(stderr, "%s\n", trap.text);
  std::abort();
}

void on_ode_error(int errnum, const char* format, va_list ap) {
  on_ode_failure("error", errnum, format, ap);
}

void on_ode_debug(int errnum, const char* format, va_list ap) {
  on_ode_failure("internal error", errnum, format, ap);
}

void on_ode_message(int, const char*, va_list) { ++ode_trap().messages; }

}  // namespace

double guard_velocity(double v, double q, double lower, double upper, double dt, double a) {
  const auto allowed = [dt, a](double distance) {
    return distance > 0.0 ? std::min(distance / dt, std::sqrt(2.0 * a * distance)) : 0.0;
  };
  if (v > 0.0) return std::min(v, allowed(upper - q));
  if (v < 0.0) return std::max(v, -allowed(q - lower));
  return v;
}

ArmSimulator::ArmSimulator(const ArmModel& model, const SimParameters& parameters)
    : model_(model),
      parameters_(parameters),
      num_joints_(model.chain.num_joints()),
      chain_data_(model.chain),
      qd_command_(Eigen::VectorXd::Zero(model.chain.num_joints())) {
  validate(model, parameters);
  const double h = parameters.dt;
  const double kp = parameters.contact_stiffness;
  const double kd = parameters.contact_damping;
  contact_erp_ = h * kp / (h * kp + kd);
  contact_cfm_ = 1.0 / (h * kp + kd);
  const int n = num_joints_;
  state_.q = parameters.initial_q;
  state_.qd = Eigen::VectorXd::Zero(n);
  state_.qd_target = Eigen::VectorXd::Zero(n);
  state_.tau = Eigen::VectorXd::Zero(n);
  bodies_.resize(n);
  joints_.resize(n);
  feedback_.resize(n);
  q_bounded_ = Eigen::VectorXd::Zero(n);
  qd_bounded_ = Eigen::VectorXd::Zero(n);

  dInitODE2(0);
  dAllocateODEDataForThread(dAllocateMaskAll);
  dSetErrorHandler(&on_ode_error);
  dSetDebugHandler(&on_ode_debug);
  dSetMessageHandler(&on_ode_message);
  build_world(parameters.initial_q);
  update_state(0.0);
}

ArmSimulator::~ArmSimulator() {
  destroy_world();
  // After a fault ODE's process-wide default threading still holds the interrupted step's job
  // list, and closing it would assert: ODE stays initialised then.
  if (!faulted_) dCloseODE();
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

  for (dGeomID& geom : obstacle_geoms_) {
    geom = dCreateSphere(obstacle_space_, 1.0);
    dGeomDisable(geom);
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

CommandOutcome ArmSimulator::command_velocities(const double* v, std::int64_t status_utime,
                                                double now) {
  CommandOutcome outcome;
  for (int j = 0; j < num_joints_; ++j) {
    const double limit = model_.chain.limits(j).velocity;
    qd_command_(j) = std::clamp(v[j], -limit, limit);
    if (qd_command_(j) != v[j]) ++outcome.clamped_joints;
  }
  last_command_time_ = now;
  state_.command_utime = status_utime;
  outcome.resumed = state_.watchdog_engaged;
  state_.watchdog_engaged = false;
  return outcome;
}

void ArmSimulator::add_permanent_obstacle(const Obstacle& obstacle) {
  obstacles_.add_permanent(obstacle);
  state_.num_obstacles = obstacles_.size();
}

ObstacleUpdate ArmSimulator::add_or_update_obstacle(int id, const Obstacle& obstacle,
                                                    double lifetime, double now) {
  if (obstacle.position.size() == 3 && obstacle.position.allFinite() &&
      std::isfinite(obstacle.radius)) {
    // The overlap rule (arm_overlap.hpp, shared with the planner), on the capsules at the
    // measured pose (chain_data_ holds that pose's kinematics only after update_clearances with
    // obstacles: compute it here).
    forward_kinematics(model_.chain, chain_data_, state_.q);
    const ArmOverlap overlap =
        arm_overlap(model_.chain, chain_data_, obstacle.position, obstacle.radius);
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

StepEvents ArmSimulator::step(double now) {
  StepEvents events;
  const double dt = parameters_.dt;
  if (!state_.watchdog_engaged && now - last_command_time_ > parameters_.watchdog_timeout) {
    state_.watchdog_engaged = true;
    events.watchdog_engaged = true;
  }
  for (int j = 0; j < num_joints_; ++j) {
    const JointLimits& limits = model_.chain.limits(j);
    const double v = state_.watchdog_engaged || faulted_ ? 0.0 : qd_command_(j);
    state_.qd_target(j) =
        guard_velocity(v, state_.q(j), limits.lower, limits.upper, dt, kLimitDeceleration);
    dJointSetHingeParam(joints_[j], dParamVel, state_.qd_target(j));
  }

  events.obstacles_expired = obstacles_.expire(now);
  state_.num_obstacles = obstacles_.size();
  place_obstacles(now);

  state_.num_contacts = 0;
  state_.contact_links = 0;
  if (!faulted_) {
    if (!advance()) {
      hold_after_fault(ode_trap().text);
      events.fault = true;
    } else if (!project_onto_limits()) {
      hold_after_fault("ODE produced a non-finite joint state");
      events.fault = true;
    }
  }
  state_.contacts_total += state_.num_contacts;
  state_.ode_warnings = ode_trap().messages;

  ++state_.steps;
  state_.sim_time = static_cast<double>(state_.steps) * dt;
  update_state(now + dt);
  return events;
}

bool ArmSimulator::advance() {
  OdeTrap& trap = ode_trap();
  std::jmp_buf target;
  if (setjmp(target) != 0) {  // ODE's error handler jumped here from inside the calls below
    trap.target = nullptr;
    return false;
  }
  trap.target = &target;
  dSpaceCollide2(reinterpret_cast<dGeomID>(arm_space_), reinterpret_cast<dGeomID>(obstacle_space_),
                 this, &ArmSimulator::near_callback);
  if (parameters_.stepper == nodes::Stepper::kQuickStep) {
    dWorldQuickStep(world_, parameters_.dt);
  } else {
    dWorldStep(world_, parameters_.dt);
  }
  dJointGroupEmpty(contact_group_);
  trap.target = nullptr;
  return true;
}

void ArmSimulator::hold_after_fault(const char* reason) {
  std::snprintf(fault_text_.data(), fault_text_.size(), "%.200s; arm held at t = %.3f s", reason,
                state_.sim_time);
  faulted_ = true;
  state_.fault = fault_text_.data();
  // The failed world is abandoned, not destroyed: its step was cut short inside ODE's threading
  // code, which asserts on the unfinished job list when torn down. That leaks it once (the fault
  // latches). The new world is at the last good pose (the state before the failed step), at rest.
  build_world(state_.q);
}

bool ArmSimulator::project_onto_limits() {
  bool outside = false;
  for (int j = 0; j < num_joints_; ++j) {
    const JointLimits& limits = model_.chain.limits(j);
    const double q = dJointGetHingeAngle(joints_[j]);
    const double qd = dJointGetHingeAngleRate(joints_[j]);
    if (!std::isfinite(q) || !std::isfinite(qd)) return false;
    double& qb = q_bounded_(j);
    double& qdb = qd_bounded_(j);
    qb = std::clamp(q, limits.lower, limits.upper);
    qdb = std::clamp(qd, -limits.velocity, limits.velocity);
    if ((qb >= limits.upper && qdb > 0.0) || (qb <= limits.lower && qdb < 0.0)) qdb = 0.0;
    outside = outside || qb != q || qdb != qd;
  }
  if (outside) place_bodies(q_bounded_, &qd_bounded_);
  return true;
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

void ArmSimulator::update_state(double t) {
  state_.joints_at_limit = 0;
  for (int j = 0; j < num_joints_; ++j) {
    const JointLimits& limits = model_.chain.limits(j);
    state_.q(j) = dJointGetHingeAngle(joints_[j]);
    state_.qd(j) = dJointGetHingeAngleRate(joints_[j]);
    if (state_.q(j) >= limits.upper - kLimitTolerance ||
        state_.q(j) <= limits.lower + kLimitTolerance) {
      state_.joints_at_limit |= std::int32_t{1} << j;
    }
    dVector3 anchor;
    dVector3 axis;
    dJointGetHingeAnchor(joints_[j], anchor);
    dJointGetHingeAxis(joints_[j], axis);
    const Eigen::Vector3d r = to_eigen(anchor) - to_eigen(dBodyGetPosition(bodies_[j]));
    const dJointFeedback& feedback = feedback_[j];
    state_.tau(j) = (to_eigen(feedback.t1) - r.cross(to_eigen(feedback.f1))).dot(to_eigen(axis));
  }
  update_clearances(t);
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
