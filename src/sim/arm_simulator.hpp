// SPDX-License-Identifier: BSD-3-Clause
// ODE simulation of a fixed-base serial arm under joint velocity control, with kinematic
// obstacles of every shape (coupling/shapes.hpp: sphere, box, capsule, plane) and fixed ones (the
// table it stands on).
//
// Model: one ODE body per moving joint (the links it moves, merged; body origin at their centre of
// mass, axes of the link frame), hinge joints (the first one to the static world, which also holds
// the base's collision shapes), gravity (0, 0, -9.81) m/s^2, fixed step dt. Hinge zero angle is
// q = 0: the bodies are jointed at the q = 0 pose and then moved to initial_q, so the measured
// joint position is the hinge angle and the joint stops (dParamLoStop/HiStop) are the URDF limits,
// which must lie inside (-pi, pi). Each hinge has a velocity motor: dParamVel = target velocity,
// dParamFMax = the joint's effort limit.
//
// Targets: a command sets per-joint velocities, clamped to +-velocity limit. Each step then applies
// the limit guard (guard_velocity, deceleration kLimitDeceleration): near a position limit the
// target towards it is reduced so that the joint brakes to a stop at the limit (0 when at or beyond
// it), since the torque-limited motor cannot stop a fast joint within one step. Watchdog: when no
// command arrived for longer than watchdog_timeout (on the caller's clock `now`), or before the
// first command, the targets are zero (hold).
//
// Obstacles (an ObstacleSet of 3-D obstacles) are geoms without a body, one per slot of the set
// and of the obstacle's shape: dCreateSphere, a box (half_extents; a rounded box, radius > 0, as
// the box of half_extents + radius around it: conservative by up to (sqrt(3) - 1) radius at a
// corner) as ODE's convex polyhedron (dCreateConvex: ODE's own box misses a thin box through a
// cylinder; ode_support.hpp), dCreateCapsule (radius, length 2 half_length along the
// obstacle's local z) or dCreatePlane (n . x = n . position + radius; ODE's planes are not
// placeable, so a moving plane moves by re-setting that d). Each step places them at their
// positions o + v (now - stamp) with their rotation, and they are not pushed. Each slot holds a
// disabled geom of every shape, and the step enables the one of its obstacle's shape: an update to
// another shape (a sphere's id updated to a box) replaces the slot's geom, allocating nothing.
// Fixtures (SimParameters::fixtures: the table, sim.yaml's `table` and `fixtures`) are geoms of the
// same kinds, placed once and never moved: they are not obstacles of the ObstacleSet (not in
// num_obstacles, the clearances or the overlap rule), but their contacts are counted like the
// obstacles'.
// The links no joint moves (the base, fixed to the world) stand on the table or against the wall
// they are mounted on: their contacts with a shape other than a sphere (an obstacle's or a
// fixture's) are not counted (and would push nothing: the base has no body), the rule of
// arm_overlap (kinematics/arm_overlap.hpp) for the planner and the overlap rule below.
// Arm-obstacle contacts are counted per geometry pair each step; with collision_response they
// become ODE contact joints that push the arm: spring-dampers (soft ERP/CFM from contact_stiffness
// kp and contact_damping kd, ERP = dt kp / (dt kp + kd), CFM = 1 / (dt kp + kd)), so that an
// obstacle placed deep inside a link pushes with a bounded force (about kp * depth) instead of a
// rigid constraint's unbounded one, with Coulomb friction (dContactApprox1). Where ODE gives no
// contact normal (a sphere centred on a cylinder's axis), the push is along the line between the
// two centres (for a plane: along its normal). Collisions between arm links are ignored.
//
// Bounded physics (docs/safety.md, "The simulator's physics"): whatever touches the arm, no joint
// passes a position limit or runs faster than its velocity limit.
// - A contact's depth correction is at most kMaxCorrectingVelocity
//   (dWorldSetContactMaxCorrectingVel), which bounds a deep contact's push to about
//   kMaxCorrectingVelocity (dt kp + kd) per contact point instead of kp * depth.
// - After every step the joints are projected onto their bounds: a q outside [lower, upper] is
//   clamped onto the limit, qd to +-velocity limit (0 pointing out of a limit it sits on), and the
//   bodies are placed at that (q, qd). This stands for the drives' saturation: an external push
//   does not drive the real iiwa's joints past their limits either.
// - Overlap rule: add_or_update_obstacle refuses (kOverlaps) a live obstacle whose solid overlaps
//   a link's capsule (SerialChain::capsules, the planner's geometry; arm_overlap with
//   obstacle_shape) at the arm's current pose; nothing changes, refusal() names the link and the
//   depth. A moving obstacle may still sweep into the arm later: the two bounds above hold then.
//   Permanent (configured) obstacles and fixtures are not checked.
// - Bounded inputs, for every shape: an obstacle's radius, a box's half-extents and a capsule's
//   half-length are each at most kMaxObstacleRadius, its centre (a plane's point) within
//   kMaxObstacleDistance of the base and its speed at most kMaxObstacleSpeed
//   (add_permanent_obstacle throws std::invalid_argument, add_or_update_obstacle returns kInvalid),
//   besides validate()'s checks of the parameters (a unit normal, an orthonormal rotation, a
//   capsule's radius > 0, ...); a fixture the same (the constructor throws). So ODE is called only
//   with shapes that passed them; with the bounded forces above nothing is known to make ODE fail.
// - If ODE fails anyway (its error or debug handler, dSetErrorHandler / dSetDebugHandler, called
//   from inside dCollide / dWorldStep on an internal assertion), the handler writes one fault line
//   to stderr ("iiwa-sim: fatal: ODE ...") and ends the process with kOdeFailureExitCode, without
//   unwinding through ODE's frames. The planner holds on the lost status; a supervisor restarts
//   the simulator, and motion resumes from the measured pose (docs/safety.md). A non-finite state
//   after a step is a fault of its own: the world is rebuilt at the last good pose at rest and the
//   fault latched (q frozen, qd 0, commands ignored; SimState::fault says why). ODE's warnings
//   (dSetMessageHandler) are counted, not printed.
//
// Real-time use: after construction nothing here allocates (ODE's step arena is reused after the
// first steps; contact joints come from a joint group emptied every step), throws or does I/O.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <ode/ode.h>
#include <Eigen/Core>

#include "dmpfield/coupling/obstacle_set.hpp"
#include "dmpfield/kinematics/arm_overlap.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "sim/arm_model.hpp"
#include "sim/ode_support.hpp"
#include "sim/sim_parameters.hpp"

namespace dmpfield::sim {

// State after the latest step (or the initial state). Vectors have size N.
struct SimState {
  double sim_time = 0.0;  // s, steps * dt
  std::int64_t steps = 0;
  Eigen::VectorXd q;          // rad, measured joint positions
  Eigen::VectorXd qd;         // rad/s, hinge angle rates
  Eigen::VectorXd qd_target;  // rad/s, motor targets of the latest step
  Eigen::VectorXd tau;        // N m, motor and stop torque on each joint's child, about its axis
  std::int64_t command_utime = 0;  // status_utime of the latest applied command, 0 before any
  bool watchdog_engaged = true;
  std::int32_t joints_at_limit = 0;  // bit j: q_j within kLimitTolerance of or beyond a limit
  // Geometry pairs in contact during the latest step, with obstacles and fixtures alike (the base
  // with a shape other than a sphere is not counted: see the file comment).
  int num_contacts = 0;
  std::int32_t contact_links = 0;  // bit b: body b (0 the base, j + 1 joint j's links) touches
  std::int64_t contacts_total = 0;
  int num_obstacles = 0;
  // m, from the measured q: the tip frame's origin to the nearest obstacle surface (the signed
  // distance of shapes.hpp), and the nearest distance between a link's capsule
  // (SerialChain::capsules(): cylinders taken as capsules, boxes as their bounding spheres, never
  // more than the true distance) and an obstacle surface (capsule_shape_contact), the planner's
  // own geometry; negative when they overlap, +infinity without obstacles. The base's capsules
  // (the links no joint moves) count only against spheres, as in arm_overlap. Fixtures (the
  // table) are not obstacles: they do not enter these.
  double tip_clearance = INFINITY;
  double arm_clearance = INFINITY;
  // Empty unless the physics failed (ODE's error or a non-finite state): then the arm is held.
  const char* fault = "";
  std::int64_t ode_warnings = 0;  // ODE's messages (dMessage) so far
};

struct CommandOutcome {
  int clamped_joints = 0;  // joints whose velocity was clamped to its limit
  bool resumed = false;    // this command released the watchdog
};

struct StepEvents {
  bool watchdog_engaged = false;  // the watchdog engaged during this step
  int obstacles_expired = 0;
  bool fault = false;  // the physics failed during this step (SimState::fault says why)
};

// The limit guard for one joint: v (rad/s) limited so that the joint can brake to a stop at the
// nearer position limit with deceleration a (rad/s^2) and does not pass it within the step,
// |v| <= min(sqrt(2 a d), d / dt) with d the distance (rad) to the limit v points at; so a joint
// at or beyond a limit gets 0 for a v pushing further out. v pointing away is unchanged.
double guard_velocity(double v, double q, double lower, double upper, double dt, double a);

class ArmSimulator {
 public:
  static constexpr double kGravity = 9.81;               // m/s^2, along -z
  static constexpr double kLimitTolerance = 1e-4;        // rad, "at the limit"
  static constexpr double kLimitDeceleration = 10.0;     // rad/s^2, braking before a limit
  static constexpr int kMaxContactPoints = 8;            // per geometry pair and step
  static constexpr int kMaxFaultLength = 255;            // chars of SimState::fault
  static constexpr double kMaxCorrectingVelocity = 1.0;  // m/s, of a contact's depth correction
  static constexpr double kMaxObstacleRadius = 100.0;    // m, an obstacle's largest radius
  static constexpr double kMaxObstacleDistance = 1e4;    // m, of its centre from the base
  static constexpr double kMaxObstacleSpeed = 1e3;       // m/s
  static constexpr int kOdeFailureExitCode = 70;         // the process's code when ODE fails
  static constexpr int kMaxFixtures = 16;                // SimParameters::fixtures

  // Throws std::invalid_argument naming the parameter: dt <= 0, watchdog_timeout <= 0,
  // contact_stiffness <= 0, contact_damping < 0, contact_friction < 0, initial_q of the wrong size
  // or outside the joint limits, joint limits outside (-pi, pi), a fixture that is not
  // Shape::is_valid() or outside the bounds of obstacles (file comment), more than kMaxFixtures.
  ArmSimulator(const ArmModel& model, const SimParameters& parameters);
  ~ArmSimulator();
  ArmSimulator(const ArmSimulator&) = delete;
  ArmSimulator& operator=(const ArmSimulator&) = delete;

  int num_joints() const { return num_joints_; }
  double dt() const { return parameters_.dt; }
  const SimState& state() const { return state_; }

  // Sets the target velocities v (rad/s, N finite values: validate messages before) answering
  // the status of utime status_utime; now is the watchdog clock (s).
  CommandOutcome command_velocities(const double* v, std::int64_t status_utime, double now);

  // Obstacles: only their solid (position (m, world), radius (m), shape, rotation, half_extents,
  // half_length, normal) and velocity (m/s) matter here; 3-D.
  // A permanent (configured) obstacle at obstacle.position at t = 0: ObstacleSet::add_permanent,
  // throws std::invalid_argument when invalid or when the simulator holds ObstacleSet::kCapacity.
  void add_permanent_obstacle(const Obstacle& obstacle);
  // ObstacleSet::update: the live obstacle `id` at obstacle.position at `now` (s, the clock of the
  // lifetimes), expiring when not refreshed for more than `lifetime` s (0: never). kOverlaps
  // (nothing changed) when the solid overlaps a link's capsule at the current pose; kInvalid
  // (nothing changed) outside the bounds (file comment) or when ObstacleSet refuses it.
  ObstacleUpdate add_or_update_obstacle(int id, const Obstacle& obstacle, double lifetime,
                                        double now);
  // Why an update was refused: "overlaps iiwa_link_7 by 0.0312 m" for the latest kOverlaps,
  // to_string(update) otherwise.
  std::string refusal(ObstacleUpdate update) const;
  bool remove_obstacle(int id);  // false when no live obstacle has that id
  void remove_all_obstacles();   // the live ones: permanent obstacles stay

  // The ODE geom that stands for the obstacle in `slot` (ObstacleSet's slots) after the latest
  // step, nullptr when none is enabled; and fixture i's (0 <= i < parameters' fixtures). For
  // tests: read it with ODE's dGeomGet* functions, never change it.
  dGeomID obstacle_geom(int slot) const {
    return slot_kinds_[slot] < 0 ? nullptr : obstacle_geoms_[slot][slot_kinds_[slot]];
  }
  dGeomID fixture_geom(int i) const { return fixture_geoms_[i]; }

  // Empty when shape, moving at `speed` (m/s), lies within the bounds of obstacles (file comment),
  // else why not ("half_extents = [200, 1, 1] m, expected each <= 100 m"). A non-finite value is
  // not named here (Shape::is_valid and Obstacle::validate refuse it). Allocates (messages).
  static std::string outside_bounds(const Shape& shape, double speed = 0.0);

  // Advances the simulation by dt; now is the watchdog and lifetime clock (s).
  StepEvents step(double now);

 private:
  static void near_callback(void* data, dGeomID o1, dGeomID o2);
  // The ODE world, spaces, bodies, hinges and obstacle geoms, at pose q at rest; and their end.
  void build_world(const Eigen::VectorXd& q);
  void destroy_world();
  // Collision and the ODE step under the error trap: false when ODE reported an error.
  void advance();
  void hold_after_fault(const char* reason);
  // Joints back onto their position and velocity limits (see "Bounded physics"); false (nothing
  // changed) when ODE's state is not finite.
  bool project_onto_limits();
  void collide(dGeomID arm_geom, dGeomID obstacle_geom);
  // Bodies at joint positions q, with joint velocities qd (at rest when qd is null).
  void place_bodies(const Eigen::VectorXd& q, const Eigen::VectorXd* qd = nullptr);
  void place_obstacles(double now);
  // From the bodies after a step, with the obstacles at time t (s, the lifetime clock).
  void update_state(double t);
  void update_clearances(double t);

  const ArmModel& model_;
  SimParameters parameters_;
  int num_joints_;
  ChainData chain_data_;
  Eigen::VectorXd qd_command_;  // rad/s, the latest command after clamping
  double last_command_time_ = 0.0;

  dWorldID world_ = nullptr;
  dSpaceID arm_space_ = nullptr;
  dSpaceID obstacle_space_ = nullptr;
  dJointGroupID contact_group_ = nullptr;
  std::vector<dBodyID> bodies_;           // N, body of joint j's child
  std::vector<dJointID> joints_;          // N hinges
  std::vector<dJointFeedback> feedback_;  // N
  // Per slot of obstacles_, one geom of each ShapeKind (index static_cast<int>(kind)), and the
  // kind whose geom is enabled (-1: none).
  using SlotGeoms = std::array<dGeomID, 4>;
  std::array<SlotGeoms, ObstacleSet::kCapacity> obstacle_geoms_{};
  std::array<int, ObstacleSet::kCapacity> slot_kinds_{};
  std::vector<dGeomID> fixture_geoms_;  // one per parameters_.fixtures, static
  // The arrays ODE's convex boxes read (ode_support.hpp), per slot and per fixture: never moved.
  std::array<ConvexBox, ObstacleSet::kCapacity> obstacle_boxes_{};
  std::vector<ConvexBox> fixture_boxes_;
  std::array<dContact, kMaxContactPoints> contacts_{};
  ObstacleSet obstacles_{3};
  SimState state_;
  Eigen::VectorXd q_bounded_;  // N, scratch of project_onto_limits
  Eigen::VectorXd qd_bounded_;
  bool faulted_ = false;
  std::array<char, kMaxFaultLength + 1> fault_text_{};
  ArmOverlap overlap_;        // of the latest kOverlaps: the link's frame and the depth (m)
  double contact_erp_ = 0.0;  // ERP and CFM of a spring-damper contact (ODE manual, "Soft ERP")
  double contact_cfm_ = 0.0;
};

}  // namespace dmpfield::sim
