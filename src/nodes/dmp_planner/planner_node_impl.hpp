// SPDX-License-Identifier: BSD-3-Clause
// Private to the PlannerNode sources (planner_node*.cpp): what they share besides the class
// (planner_node.hpp): the arm's reach for goals and the member templates that publish and that
// reject a message (the kinds: planner_rejections.hpp).
#pragma once

#include <cstdint>
#include <vector>

#include "dmp_planner/planner_node.hpp"

namespace dmpfield::planner_node {

// The arm's reach for goals (planner_node_goal.cpp).
GoalReach goal_reach(const SerialChain& chain);

template <class Message>
void PlannerNode::publish(const char* channel, const Message& message,
                          std::vector<std::uint8_t>& buffer) {
  const int size = nodes::encode_signed(message, buffer.data(), static_cast<int>(buffer.size()),
                                        channel, key_.get(), key_ ? nodes::unix_utime_now() : 0);
  if (size < 0 || lcm_.publish(channel, buffer.data(), size) != 0) {
    if (nodes::should_log(++publish_failures_)) {
      log_.print(stderr, "dmp-planner: publishing %s failed (%lld times)\n", channel,
                 publish_failures_);
    }
  }
}

template <class Reason>
void PlannerNode::reject(const char* channel, int kind, std::int64_t sender_id, Reason reason) {
  const long long count = kind == kStatusNotAfter ? ++statuses_ignored_ : ++rejected_;
  if (rejection_log_.count(kind, sender_id)) {
    log_.print(stderr, "dmp-planner: %s %s: %s (%lld of this kind, %lld %s so far)\n",
               kind == kStatusNotAfter ? "ignored" : "rejected", channel, reason().c_str(),
               rejection_log_.total(kind), count, kind == kStatusNotAfter ? "ignored" : "rejected");
  }
}

}  // namespace dmpfield::planner_node
