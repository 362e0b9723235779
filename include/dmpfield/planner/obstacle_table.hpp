// The obstacles a planner knows: permanent ones from its configuration and live ones received
// at run time, keyed by id, moving with their velocity and expiring when not refreshed.
#pragma once

#include <array>

#include "dmpfield/coupling/obstacle_field.hpp"

namespace dmpfield {

enum class ObstacleUpdate {
  kAdded,
  kUpdated,
  kRemoved,
  kUnknownId,  // remove of an id that is not in the table
  kFull,       // no room for another obstacle: nothing changed
  kInvalid,    // the obstacle failed Obstacle::validate or its dimension: nothing changed
};

const char* to_string(ObstacleUpdate update);

// Fixed capacity: updates, expiry and queries allocate nothing.
class ObstacleTable {
 public:
  static constexpr int kCapacity = 64;

  // Obstacles of `dimension` (1..kMaxFieldDimension) entries; `clearance_radius` (>= 0, m) is
  // added to every radius in the field so that a point keeps that much more distance.
  explicit ObstacleTable(int dimension, double clearance_radius = 0.0);

  // A permanent obstacle (from a configuration) whose position at time t is
  // position + velocity * t. Throws std::invalid_argument when invalid or the table is full.
  void add_permanent(const Obstacle& obstacle);

  // A live obstacle keyed by id, at `position` at time `now` (s, the planner clock) and moving
  // with its velocity; removed when not refreshed within `lifetime` s (0: never). Never throws.
  ObstacleUpdate update(int id, const Obstacle& obstacle, double lifetime, double now);
  ObstacleUpdate remove(int id);
  void remove_all_live();

  // Drops expired live obstacles and moves every obstacle to its position at `now`; the
  // contiguous view below then holds them, radius inflated by the clearance radius.
  void advance_to(double now);

  // advance_to's obstacles, for obstacle_coupling().
  const Obstacle* field_obstacles() const { return field_.data(); }
  // The same obstacles with their true radius, for clearance measurements.
  const Obstacle* obstacles() const { return current_.data(); }
  int size() const { return count_; }
  int live_count() const;
  int dimension() const { return dimension_; }

 private:
  struct Entry {
    Obstacle obstacle;  // position at `stamp`
    double stamp = 0.0;
    double lifetime = 0.0;
    int id = 0;
    bool permanent = false;
  };
  bool valid(const Obstacle& obstacle) const;
  void erase(int index);

  int dimension_;
  double clearance_radius_;
  int count_ = 0;
  std::array<Entry, kCapacity> entries_;
  std::array<Obstacle, kCapacity> current_;
  std::array<Obstacle, kCapacity> field_;
};

}  // namespace dmpfield
