#include "iiwa_sim/obstacle_table.hpp"

namespace dmpfield::sim {

ObstacleUpdate ObstacleTable::upsert(const Obstacle& obstacle, double now, int& slot) {
  int free_slot = -1;
  for (int i = 0; i < kCapacity; ++i) {
    if (active_[i] && slots_[i].id == obstacle.id) {
      slots_[i] = obstacle;
      refreshed_[i] = now;
      slot = i;
      return ObstacleUpdate::kUpdated;
    }
    if (!active_[i] && free_slot < 0) free_slot = i;
  }
  if (free_slot < 0) return ObstacleUpdate::kTableFull;
  slots_[free_slot] = obstacle;
  refreshed_[free_slot] = now;
  active_[free_slot] = true;
  ++size_;
  slot = free_slot;
  return ObstacleUpdate::kAdded;
}

int ObstacleTable::remove(int id) {
  for (int i = 0; i < kCapacity; ++i) {
    if (active_[i] && slots_[i].id == id) {
      active_[i] = false;
      --size_;
      return i;
    }
  }
  return -1;
}

void ObstacleTable::clear() {
  active_.fill(false);
  size_ = 0;
}

void ObstacleTable::advance(double dt) {
  for (int i = 0; i < kCapacity; ++i) {
    if (active_[i]) slots_[i].position += slots_[i].velocity * dt;
  }
}

}  // namespace dmpfield::sim
