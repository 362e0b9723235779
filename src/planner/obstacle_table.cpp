#include "dmpfield/planner/obstacle_table.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dmpfield {

const char* to_string(ObstacleUpdate update) {
  switch (update) {
    case ObstacleUpdate::kAdded:
      return "added";
    case ObstacleUpdate::kUpdated:
      return "updated";
    case ObstacleUpdate::kRemoved:
      return "removed";
    case ObstacleUpdate::kUnknownId:
      return "unknown id";
    case ObstacleUpdate::kFull:
      return "table full";
    case ObstacleUpdate::kInvalid:
      return "invalid obstacle";
  }
  return "?";
}

ObstacleTable::ObstacleTable(int dimension, double clearance_radius)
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

bool ObstacleTable::valid(const Obstacle& obstacle) const {
  if (obstacle.position.size() != dimension_ || obstacle.velocity.size() != dimension_) {
    return false;
  }
  try {
    obstacle.validate();
  } catch (const std::invalid_argument&) {
    return false;
  }
  return true;
}

void ObstacleTable::add_permanent(const Obstacle& obstacle) {
  if (obstacle.position.size() != dimension_) {
    std::ostringstream message;
    message << "obstacle position has " << obstacle.position.size() << " values, expected "
            << dimension_;
    throw std::invalid_argument(message.str());
  }
  obstacle.validate();
  if (count_ == kCapacity) throw std::invalid_argument("more than 64 obstacles");
  Entry& entry = entries_[count_++];
  entry = Entry{obstacle, 0.0, 0.0, -count_, true};
}

ObstacleUpdate ObstacleTable::update(int id, const Obstacle& obstacle, double lifetime,
                                     double now) {
  if (!valid(obstacle) || !(std::isfinite(lifetime) && lifetime >= 0.0)) {
    return ObstacleUpdate::kInvalid;
  }
  for (int i = 0; i < count_; ++i) {
    if (!entries_[i].permanent && entries_[i].id == id) {
      entries_[i] = Entry{obstacle, now, lifetime, id, false};
      return ObstacleUpdate::kUpdated;
    }
  }
  if (count_ == kCapacity) return ObstacleUpdate::kFull;
  entries_[count_++] = Entry{obstacle, now, lifetime, id, false};
  return ObstacleUpdate::kAdded;
}

void ObstacleTable::erase(int index) {
  for (int i = index; i + 1 < count_; ++i) entries_[i] = entries_[i + 1];
  --count_;
}

ObstacleUpdate ObstacleTable::remove(int id) {
  for (int i = 0; i < count_; ++i) {
    if (!entries_[i].permanent && entries_[i].id == id) {
      erase(i);
      return ObstacleUpdate::kRemoved;
    }
  }
  return ObstacleUpdate::kUnknownId;
}

void ObstacleTable::remove_all_live() {
  for (int i = count_ - 1; i >= 0; --i) {
    if (!entries_[i].permanent) erase(i);
  }
}

int ObstacleTable::live_count() const {
  int live = 0;
  for (int i = 0; i < count_; ++i) live += entries_[i].permanent ? 0 : 1;
  return live;
}

void ObstacleTable::advance_to(double now) {
  for (int i = count_ - 1; i >= 0; --i) {
    const Entry& entry = entries_[i];
    if (!entry.permanent && entry.lifetime > 0.0 && now - entry.stamp > entry.lifetime) erase(i);
  }
  for (int i = 0; i < count_; ++i) {
    const Entry& entry = entries_[i];
    current_[i] = entry.obstacle;
    current_[i].position += (now - entry.stamp) * entry.obstacle.velocity;
    field_[i] = current_[i];
    field_[i].radius += clearance_radius_;
  }
}

}  // namespace dmpfield
