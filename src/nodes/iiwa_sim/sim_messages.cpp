// SPDX-License-Identifier: BSD-3-Clause
// SimNode (sim_node_impl.hpp): the status it publishes (through its protocol's link) and the
// obstacles it receives, authenticated (with a key) and checked before they are applied; the
// small classes StatusDropper, RunClock and SimObstacleGate.
#include <cmath>
#include <cstdint>
#include <string>

#include "common/channels.hpp"
#include "common/obstacle_messages.hpp"
#include "iiwa_sim/sim_node_impl.hpp"

namespace dmpfield::sim {
namespace {

// The simulator's obstacles as the table apply_obstacles updates (geometry only: the field gains
// do not matter here).
struct ObstacleTable {
  ArmSimulator& sim;
  ObstacleUpdate update(int id, const Obstacle& obstacle, double lifetime, double now) {
    return sim.add_or_update_obstacle(id, obstacle, lifetime, now);
  }
  void remove(int id) { sim.remove_obstacle(id); }
  std::string refusal(ObstacleUpdate update) const { return sim.refusal(update); }
};

// The log's name for a refused entry of an OBSTACLES message.
constexpr const char* kObstacleEntries = "OBSTACLES entry";

}  // namespace

bool StatusDropper::drop() {
  if (share_ > 0.0 && uniform_(random_) < share_) {
    ++dropped_;
    return true;
  }
  return false;
}

bool RunClock::new_second(double sim_time) {
  const auto second = static_cast<long long>(std::floor(sim_time + 1e-9));
  if (second <= last_second_) return false;
  last_second_ = second;
  return true;
}

SimObstacleGate::SimObstacleGate(nodes::Rejections& rejections, nodes::RefusalCount& count,
                                 std::shared_ptr<const nodes::MessageKey> key,
                                 const ObstacleBounds& bounds)
    : rejections_(rejections),
      count_(count),
      in_(rejections, nodes::kObstaclesChannel, count,
          obstacle_kind(nodes::ObstacleRefusal::kInvalid), std::move(key), true),
      bounds_(bounds) {
  in_.message().obstacles.reserve(ObstacleSet::kCapacity);
}

void SimObstacleGate::receive(const void* data, int size, std::int64_t receipt_utime,
                              ArmSimulator& sim, double now) {
  const obstacles_t* message = in_.receive(data, size, receipt_utime);
  if (message == nullptr) return;
  ObstacleTable table{sim};
  nodes::apply_obstacles(*message, receipt_utime, now, Obstacle{}, bounds_, table, owners_,
                         [this, message](nodes::ObstacleRefusal refusal, auto reason) {
                           rejections_.reject(kObstacleEntries, obstacle_kind(refusal),
                                              message->sender_id, count_, reason);
                         });
}

bool SimNode::publish_status() {
  const std::int64_t utime = arm_->fill_status(sim_->state(), refusals_);
  const bool published = !dropper_.drop();
  if (published) arm_->publish_status();
  lockstep_.await(utime, published);  // the lockstep loop awaits the answer to this utime
  return published;
}

}  // namespace dmpfield::sim
