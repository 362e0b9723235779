// Fixed-capacity table of the simulator's spherical obstacles, keyed by id. No allocation after
// construction: the slots are a std::array.
#pragma once

#include <array>

#include <Eigen/Core>

namespace dmpfield::sim {

struct Obstacle {
  int id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, world frame
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s, world frame
  double radius = 0.0;                                 // m, >= 0
  double lifetime = 0.0;  // s without refresh before expiry; 0 = never expires
};

enum class ObstacleUpdate { kAdded, kUpdated, kTableFull };

class ObstacleTable {
 public:
  static constexpr int kCapacity = 64;

  // Adds the obstacle or replaces the one with the same id; now (s) is its refresh time.
  // kTableFull when the id is new and all kCapacity slots are taken (nothing changes).
  ObstacleUpdate upsert(const Obstacle& obstacle, double now, int& slot);
  // Slot of the removed obstacle, -1 when no obstacle has that id.
  int remove(int id);
  void clear();
  // Frees the slots of obstacles with lifetime > 0 not refreshed for longer than lifetime; calls
  // on_expired(slot, id) for each before freeing it. Returns how many expired.
  template <typename OnExpired>
  int expire(double now, OnExpired&& on_expired);
  // position += velocity * dt for every obstacle.
  void advance(double dt);

  bool active(int slot) const { return active_[slot]; }
  const Obstacle& obstacle(int slot) const { return slots_[slot]; }
  int size() const { return size_; }

 private:
  std::array<Obstacle, kCapacity> slots_{};
  std::array<double, kCapacity> refreshed_{};
  std::array<bool, kCapacity> active_{};
  int size_ = 0;
};

template <typename OnExpired>
int ObstacleTable::expire(double now, OnExpired&& on_expired) {
  int expired = 0;
  for (int slot = 0; slot < kCapacity; ++slot) {
    const Obstacle& o = slots_[slot];
    if (active_[slot] && o.lifetime > 0.0 && now - refreshed_[slot] > o.lifetime) {
      on_expired(slot, o.id);
      active_[slot] = false;
      --size_;
      ++expired;
    }
  }
  return expired;
}

}  // namespace dmpfield::sim
