// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The obstacles a process knows, over which the fields are summed (report eq. 3.9): permanent
/// ones from a configuration and live ones received at run time, keyed by an int id, moving with
/// their constant velocity and expiring when not refreshed within their lifetime.
///
/// Motion: an obstacle stored at time `stamp` (s, the caller's clock) with centre o and velocity v
/// is at o + v (t - stamp) at time t. Permanent obstacles have stamp 0.
/// Slots: an obstacle keeps its slot (0..kCapacity-1) from insertion until it is removed or
/// expires, so that a caller can hold one resource per slot (the simulator's ODE geoms); a new
/// obstacle takes the lowest free slot.
/// Real-time use: fixed capacity, nothing allocates after construction, and only the constructor
/// and add_permanent (configuration time) throw.
#pragma once

#include <array>
#include <cstdint>

#include "dmpfield/coupling/obstacle_field.hpp"

namespace dmpfield {

/// Outcome of an ObstacleSet change (and of a simulator's obstacle handling).
enum class ObstacleUpdate {
  kAdded,      ///< update of a new id: it took a free slot
  kUpdated,    ///< update of a live id: replaced in its slot
  kRemoved,    ///< remove of a live id
  kUnknownId,  ///< remove of an id that no live obstacle has
  kFull,       ///< no free slot for a new id: nothing changed
  kInvalid,   ///< the obstacle, its dimension, the lifetime or the time is invalid: nothing changed
  kOverlaps,  ///< refused by a physics simulator: the sphere overlaps the arm (never from
              ///< ObstacleSet)
};

/// "added", "updated", "removed", "unknown id", "table full", "invalid obstacle", "overlaps the
/// arm" (static text, for log lines; no allocation).
const char* to_string(ObstacleUpdate update);

/// The obstacles of one process in fixed slots (see the file comment). Not thread-safe.
class ObstacleSet {
 public:
  static constexpr int kCapacity = 64;  ///< slots: permanent and live obstacles together

  /// Obstacles of `dimension` entries (1..kMaxFieldDimension, the position DMP's D);
  /// `clearance_radius` (m, finite, >= 0) is added to every radius (and semi-axis) in
  /// field_obstacles() so that the field keeps a point that much further away: for every shape
  /// the exact Minkowski sum of the solid and a ball of that radius (a box rounded by it, a
  /// plane moved along its normal, a capsule thickened). Throws
  /// std::invalid_argument naming the parameter and its value.
  explicit ObstacleSet(int dimension, double clearance_radius = 0.0);

  /// From now on field_obstacles() carry modulation_tau = tau (s, finite, > 0): the time scale
  /// of the DMP the field acts on (the modulation field's C acts on tau dz/dt; EQUATIONS.md,
  /// "Rotational modulation"), whatever each obstacle was given. 0 (the default): each keeps
  /// its own. Throws std::invalid_argument for another value.
  void set_modulation_tau(double tau);

  /// A permanent obstacle (configuration time): at obstacle.position at t = 0, never expires, not
  /// addressed by update, remove or remove_all_live. Throws std::invalid_argument when it fails
  /// Obstacle::validate, has another dimension or no slot is free.
  void add_permanent(const Obstacle& obstacle);

  /// Adds the live obstacle `id`, or replaces the one with that id in its slot: at
  /// obstacle.position at time `now` (s) and removed by expire once not refreshed for more than
  /// `lifetime` s (0: never). kInvalid unless obstacle.is_valid(), it has `dimension` entries,
  /// lifetime is finite and >= 0 and now is finite; kFull for a new id without a free slot.
  ObstacleUpdate update(int id, const Obstacle& obstacle, double lifetime, double now);
  ObstacleUpdate remove(int id);  ///< kRemoved or kUnknownId
  void remove_all_live();         ///< removes every live obstacle; the permanent ones stay

  /// Removes the live obstacles with lifetime > 0 and now - stamp > lifetime; returns how many.
  int expire(double now);

  /// True when `slot` holds an obstacle. Precondition: 0 <= slot < kCapacity.
  bool active(int slot) const { return entries_[slot].active; }
  /// The id of the obstacle in `slot`: a live obstacle's own, -(slot + 1) for a permanent one
  /// (negative ids are reserved for configured obstacles). Precondition: active(slot).
  int id(int slot) const { return entries_[slot].permanent ? -(slot + 1) : entries_[slot].id; }
  /// The obstacle in `slot` at time `now` (s): position o + v (now - stamp), its true radius.
  /// Precondition: active(slot).
  Obstacle at(int slot, double now) const;

  /// Copies every obstacle at(slot, now), in slot order, into the contiguous arrays below, which
  /// then hold gathered() obstacles until the next gather. While no obstacle was added, updated,
  /// removed or expired (and modulation_tau kept) since the last gather, only their centres are
  /// moved on: the same numbers without copying every obstacle twice a tick.
  void gather(double now);
  /// True radii, for clearances (min_surface_distance).
  const Obstacle* obstacles() const { return current_.data(); }
  /// Radii + clearance_radius (every shape's), for obstacle_coupling.
  const Obstacle* field_obstacles() const { return field_.data(); }
  int gathered() const { return gathered_; }  ///< how many the last gather copied
  /// Counts the gathers whose obstacles differ from the gather before: the set changed, or some
  /// obstacle moves (a velocity other than zero). Equal revisions: the same obstacles at the same
  /// places, so a result computed from them (the planner's goal check) still holds.
  std::uint64_t revision() const { return revision_; }

  int size() const { return size_; }  ///< permanent and live obstacles held now

 private:
  struct Entry {
    Obstacle obstacle;  ///< at obstacle.position at `stamp`
    double stamp = 0.0;
    double lifetime = 0.0;
    int id = 0;
    bool permanent = false;
    bool active = false;
  };
  int find_live(int id) const;  ///< its slot, -1 when no live obstacle has that id
  int free_slot() const;        ///< the lowest, -1 when full

  int dimension_;
  double clearance_radius_;
  double modulation_tau_ = 0.0;  // s; 0: the obstacles' own
  int size_ = 0;
  int gathered_ = 0;
  bool changed_ = true;  // the set changed since the last gather: copy every obstacle again
  bool moving_ = false;  // some gathered obstacle has a velocity other than zero
  std::uint64_t revision_ = 0;
  std::array<int, kCapacity> slot_of_{};  // the slot of each gathered obstacle
  std::array<Entry, kCapacity> entries_;
  std::array<Obstacle, kCapacity> current_;
  std::array<Obstacle, kCapacity> field_;
};

}  // namespace dmpfield
