// SPDX-License-Identifier: BSD-3-Clause
// Validation of incoming LCM messages at a node's boundary. Each check returns the first problem
// found as a MessageCheck (no allocation, no exception, so handlers may call it on every message);
// describe() turns it into a one-line reason for the log.
#pragma once

#include <string>

#include "dmpfield/iiwa_command_t.hpp"
#include "dmpfield/iiwa_status_t.hpp"
#include "dmpfield/obstacle_t.hpp"
#include "dmpfield/obstacles_t.hpp"
#include "dmpfield/planner_goal_t.hpp"
#include "drake/lcmt_iiwa_command.hpp"
#include "drake/lcmt_iiwa_status.hpp"

namespace dmpfield::nodes {

enum class MessageFault {
  kNone,
  kCountMismatch,  // a num_* count differs from what the receiver expects (bound)
  kSizeMismatch,   // an array's length (value) differs from its num_* count (bound)
  kNonFinite,      // NaN or infinite where a finite number is required
  kInfiniteGain,   // +inf gain (NaN or <= 0 select the planner default, +inf is an error)
  kNegative,       // below 0 where >= 0 is required
  kBadEnum,        // an enumeration constant outside [0, bound]
  kZeroNorm,       // a quaternion with a norm (value) too small to normalise
  kUndecodable,    // the bytes are not a message of the type named by `field`
  kStale,          // a timestamp older than the receiver accepts: age (value) > bound, s
  kFuture,         // a timestamp ahead of the receiver's clock by more than bound (s)
  kAboveBound,     // a magnitude (value) above the receiver's bound
  kOutsideBox,     // a coordinate (value) beyond the workspace box's face at bound
  kBadSemiAxes,    // obstacle semi_axes (value at index) neither all 0 nor all > 0 with
                   // FIELD_VOLUMETRIC (bound: the entry's field code)
  kNotPositive,    // a shape parameter (value) not > 0 where the shape needs it (bound: the
                   // obstacle's shape code): a box's half_extents, a capsule's radius
  kNotUnit,        // a vector or quaternion whose norm (value) is not within bound of 1: a
                   // plane's normal, a box's or capsule's orientation (which may also be all 0)
  kNotOfShape,     // a field (value) that the obstacle's shape (bound: its code) does not use,
                   // nonzero: the sender meant another shape, so the entry is not guessed at
};

// field: name of the offending field as in the .lcm file; index: array index, -1 for a scalar.
struct MessageCheck {
  MessageFault fault = MessageFault::kNone;
  const char* field = "";
  int index = -1;
  double value = 0.0;
  double bound = 0.0;

  bool ok() const { return fault == MessageFault::kNone; }
};

// "joint_velocity[2] = nan, expected a finite number"; "ok" when check.ok().
std::string describe(const MessageCheck& check);

// IIWA_COMMAND for an arm of num_joints joints: num_joints matches, the array has num_joints
// entries, every velocity (rad/s) is finite. Limits are not checked here (the receiver clamps).
MessageCheck check_iiwa_command(const iiwa_command_t& msg, int num_joints);

// IIWA_STATUS from an arm of num_joints joints: counts match, positions, velocities and torques
// are finite.
MessageCheck check_iiwa_status(const iiwa_status_t& msg, int num_joints);

// Framing of an OBSTACLES message: obstacles has num_obstacles entries (>= 0). The entries are
// checked one by one with check_obstacle, so that one bad entry does not discard the others.
MessageCheck check_obstacles(const obstacles_t& msg);

// One obstacle entry: action and field are known constants, id >= 0 unless REMOVE_ALL (negative
// ids belong to the obstacles a process read from its configuration). For ADD_OR_UPDATE also:
// shape a known constant (SHAPE_SPHERE .. SHAPE_PLANE), position and velocity finite, radius
// finite and >= 0, every shape field (orientation, half_extents, half_length, normal) finite, and
// per shape (kShapeUnitTolerance for "unit"):
//   sphere:  semi_axes all 0 (the sphere of radius) or all > 0 with FIELD_VOLUMETRIC (an
//            ellipsoid); orientation, half_extents, half_length, normal all 0;
//   box:     half_extents all > 0; orientation unit or all 0 (the identity); radius >= 0 (the
//            rounding); half_length, normal, semi_axes all 0;
//   capsule: radius > 0, half_length >= 0; orientation unit or all 0; half_extents, normal,
//            semi_axes all 0;
//   plane:   normal unit; radius >= 0 (the offset); orientation, half_extents, half_length,
//            semi_axes all 0;
// lifetime finite and >= 0, gains (lambda_, beta, eta, influence) not +inf. A field the shape does
// not use must be 0 (kNotOfShape), not ignored: a nonzero one means the sender meant another
// shape (a box sent without its shape code), and guessing would put the wrong solid near the arm.
// REMOVE and REMOVE_ALL entries need only a valid action.
MessageCheck check_obstacle(const obstacle_t& obstacle);

// How far from 1 the norm of a plane's normal or of an orientation quaternion may be.
inline constexpr double kShapeUnitTolerance = 1e-6;

// "sphere", "box", "capsule", "plane" for an obstacle_t shape code, "unknown" for another.
const char* shape_code_name(int code);

// A received message: decoded with decode_message (bounded_decode.hpp: no exception, overread or
// unbounded allocation for a corrupt count or string length)
// and checked with the check_* function of its type; kUndecodable when the bytes are not a
// message of that type. msg is left unspecified unless the result is ok.
MessageCheck receive_iiwa_status(const void* data, int size, int num_joints, iiwa_status_t& msg);
MessageCheck receive_iiwa_command(const void* data, int size, int num_joints, iiwa_command_t& msg);
// The framing only: check each entry with check_obstacle.
MessageCheck receive_obstacles(const void* data, int size, obstacles_t& msg);
MessageCheck receive_planner_goal(const void* data, int size, planner_goal_t& msg);

// The largest amplitude factor PLANNER_GOAL's AMPLITUDE command carries.
inline constexpr double kMaxGoalAmplitude = 10.0;
// PLANNER_GOAL: command GOAL, STOP or AMPLITUDE; GOAL: position finite and, when has_orientation,
// orientation finite with norm >= 1e-6; AMPLITUDE: amplitude finite in [0, kMaxGoalAmplitude].
MessageCheck check_planner_goal(const planner_goal_t& msg);

// Drake's iiwa messages (planner and simulator with --protocol drake).
// lcmt_iiwa_status: num_joints matches, every array has num_joints entries, measured positions and
// estimated velocities finite (the other arrays are not used).
MessageCheck check_drake_iiwa_status(const ::drake::lcmt_iiwa_status& msg, int num_joints);
// lcmt_iiwa_command in position control: num_joints matches, joint_position has num_joints finite
// entries; num_torques is 0, or num_joints with finite torques (accepted and ignored).
MessageCheck check_drake_iiwa_command(const ::drake::lcmt_iiwa_command& msg, int num_joints);
MessageCheck receive_drake_iiwa_status(const void* data, int size, int num_joints,
                                       ::drake::lcmt_iiwa_status& msg);
// Both counts (num_joints, num_torques) are bounded by the data before decoding.
MessageCheck receive_drake_iiwa_command(const void* data, int size, int num_joints,
                                        ::drake::lcmt_iiwa_command& msg);

// The LCM type of a message found by its fingerprint (the first 8 bytes of every LCM message):
// "dmpfield.iiwa_status_t", "drake.lcmt_iiwa_command", ... for the project's and Drake's iiwa
// types, nullptr for any other.
const char* lcm_type_by_fingerprint(const void* data, int size);

// describe(check) for a received message; when the message was undecodable because it is another
// known type (by fingerprint), says which, e.g. "not a decodable iiwa_status_t: it is a
// drake.lcmt_iiwa_status message (by its fingerprint); a process of the other protocol publishes
// on this channel". Allocates: call it only for a line that is logged.
std::string describe_received(const MessageCheck& check, const void* data, int size);

}  // namespace dmpfield::nodes
