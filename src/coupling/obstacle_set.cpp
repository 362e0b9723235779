// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/coupling/obstacle_set.hpp"

#include <cmath>
#include <cstddef>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace dmpfield {

const char* to_string(ObstacleUpdate update) {
  static constexpr const char* kNames[] = {"added",           "updated",    "removed",
                                           "unknown id",      "table full", "invalid obstacle",
                                           "overlaps the arm"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(ObstacleUpdate::kOverlaps) + 1,
                "a name for every ObstacleUpdate");
  const auto index = static_cast<std::size_t>(update);
  return index < std::size(kNames) ? kNames[index] : "?";
}

ObstacleSet::ObstacleSet(int dimension, double clearance_radius)
    : dimension_(dimension), clearance_radius_(clearance_radius) {
  if (dimension < 1 || dimension > kMaxFieldDimension) {
    std::ostringstream message;
    message << "obstacle dimension = " << dimension << ": expected 1.." << kMaxFieldDimension;
    throw std::invalid_argument(message.str());
  }
  if (!(std::isfinite(clearance_radius) && clearance_radius >= 0.0)) {
    std::ostringstream message;
    message << "clearance_radius = " << clearance_radius << ": expected a finite value >= 0";
    throw std::invalid_argument(message.str());
  }
}

void ObstacleSet::add_permanent(const Obstacle& obstacle) {
  if (obstacle.position.size() != dimension_) {
    std::ostringstream message;
    message << "obstacle position has " << obstacle.position.size() << " values, expected "
            << dimension_;
    throw std::invalid_argument(message.str());
  }
  obstacle.validate();
  const int slot = free_slot();
  if (slot < 0) {
    std::ostringstream message;
    message << "more than " << kCapacity << " obstacles";
    throw std::invalid_argument(message.str());
  }
  entries_[slot] = Entry{obstacle, 0.0, 0.0, 0, true, true};
  ++size_;
  changed_ = true;
}

ObstacleUpdate ObstacleSet::update(int id, const Obstacle& obstacle, double lifetime, double now) {
  if (obstacle.position.size() != dimension_ || !obstacle.is_valid() ||
      !(std::isfinite(lifetime) && lifetime >= 0.0) || !std::isfinite(now)) {
    return ObstacleUpdate::kInvalid;
  }
  int slot = find_live(id);
  const ObstacleUpdate result = slot >= 0 ? ObstacleUpdate::kUpdated : ObstacleUpdate::kAdded;
  if (slot < 0) slot = free_slot();
  if (slot < 0) return ObstacleUpdate::kFull;
  entries_[slot] = Entry{obstacle, now, lifetime, id, false, true};
  if (result == ObstacleUpdate::kAdded) ++size_;
  changed_ = true;
  return result;
}

ObstacleUpdate ObstacleSet::remove(int id) {
  const int slot = find_live(id);
  if (slot < 0) return ObstacleUpdate::kUnknownId;
  entries_[slot].active = false;
  --size_;
  changed_ = true;
  return ObstacleUpdate::kRemoved;
}

void ObstacleSet::remove_all_live() {
  for (Entry& entry : entries_) {
    if (entry.active && !entry.permanent) {
      entry.active = false;
      --size_;
      changed_ = true;
    }
  }
}

int ObstacleSet::expire(double now) {
  int expired = 0;
  for (Entry& entry : entries_) {
    if (entry.active && !entry.permanent && entry.lifetime > 0.0 &&
        now - entry.stamp > entry.lifetime) {
      entry.active = false;
      --size_;
      ++expired;
      changed_ = true;
    }
  }
  return expired;
}

Obstacle ObstacleSet::at(int slot, double now) const {
  const Entry& entry = entries_[slot];
  Obstacle obstacle = entry.obstacle;
  move_centre(obstacle.position, obstacle.velocity, now - entry.stamp);
  return obstacle;
}

void ObstacleSet::set_modulation_tau(double tau) {
  if (!(std::isfinite(tau) && tau >= 0.0)) {
    std::ostringstream message;
    message << "modulation_tau = " << tau
            << ": expected a finite value > 0 (0: the obstacles' own)";
    throw std::invalid_argument(message.str());
  }
  modulation_tau_ = tau;
  changed_ = true;
}

void ObstacleSet::gather(double now) {
  if (!changed_) {
    if (!moving_) return;  // nothing moves: the arrays hold these numbers already
    ++revision_;
    // The same obstacles as at the last gather: only the centres move (at()'s arithmetic,
    // o + v (now - stamp)); every other member is already in both arrays.
    for (int k = 0; k < gathered_; ++k) {
      const Entry& entry = entries_[slot_of_[k]];
      FieldVector& position = current_[k].position;
      position = entry.obstacle.position;
      move_centre(position, entry.obstacle.velocity, now - entry.stamp);
      field_[k].position = position;
    }
    return;
  }
  ++revision_;
  gathered_ = 0;
  moving_ = false;
  for (int slot = 0; slot < kCapacity; ++slot) {
    if (!entries_[slot].active) continue;
    if (!entries_[slot].obstacle.velocity.isZero(0.0)) moving_ = true;
    slot_of_[gathered_] = slot;
    current_[gathered_] = at(slot, now);
    field_[gathered_] = current_[gathered_];
    // Every shape is a core dilated by radius: this is the exact Minkowski sum with the ball.
    field_[gathered_].radius += clearance_radius_;
    // An ellipsoid (volumetric field) grows by the same margin along each of its axes.
    field_[gathered_].semi_axes.array() += clearance_radius_;
    if (modulation_tau_ > 0.0) field_[gathered_].modulation_tau = modulation_tau_;
    ++gathered_;
  }
  changed_ = false;
}

int ObstacleSet::find_live(int id) const {
  for (int slot = 0; slot < kCapacity; ++slot) {
    const Entry& entry = entries_[slot];
    if (entry.active && !entry.permanent && entry.id == id) return slot;
  }
  return -1;
}

int ObstacleSet::free_slot() const {
  for (int slot = 0; slot < kCapacity; ++slot) {
    if (!entries_[slot].active) return slot;
  }
  return -1;
}

}  // namespace dmpfield
