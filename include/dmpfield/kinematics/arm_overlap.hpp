// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The overlap rule shared by dmp-planner and iiwa-sim (docs/safety.md, "The simulator's physics"):
/// a sphere that overlaps one of the chain's link capsules (SerialChain::capsules, the geometry of
/// the whole-arm avoidance) at the arm's current pose is refused as a new or moved obstacle, so
/// that both processes agree on which obstacles they hold. Units: m, world frame (the chain's
/// base).
#pragma once

#include <string>

#include <Eigen/Core>

#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"

namespace dmpfield {

/// The deepest overlap of a sphere with the arm's capsules.
struct ArmOverlap {
  int frame = -1;      ///< SerialChain frame of the deepest overlapping link, -1 when none
  double depth = 0.0;  ///< m, how far the surfaces interpenetrate there (> 0), 0 when none
  bool overlaps() const { return frame >= 0; }  ///< true when some capsule overlaps the sphere
};

/// The deepest overlap of the sphere (centre, radius) with `chain`'s capsules at the pose whose
/// forward kinematics `data` holds (forward_kinematics called first). A sphere that only touches
/// a capsule (distance 0) does not overlap. Non-finite inputs give no overlap (the caller's
/// checks refuse them). No allocation.
ArmOverlap arm_overlap(const SerialChain& chain, const ChainData& data,
                       const Eigen::Vector3d& centre, double radius);

/// The same rule for a solid of any shape (capsule_shape_contact per capsule); a shape other than
/// a sphere may overlap the links no joint moves (the base stands on its table). An invalid shape
/// gives no overlap (the caller's checks refuse it). No allocation.
ArmOverlap arm_overlap(const SerialChain& chain, const ChainData& data, const Shape& shape);

/// "overlaps iiwa_link_7 by 0.109 m at the arm's current pose (...)": the reason logged for a
/// refused obstacle. Precondition: overlap.overlaps(). Allocates (log lines only).
std::string describe(const SerialChain& chain, const ArmOverlap& overlap);

}  // namespace dmpfield
