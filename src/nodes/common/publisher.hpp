// SPDX-License-Identifier: BSD-3-Clause
// The one sending path of the nodes, the counterpart of receiver.hpp: a message with a sender
// (the project's types) is stamped with the node's sender id and its next sequence (sender.hpp),
// encoded into the caller's buffer, signed with the key when there is one (message_auth.hpp;
// Drake's types and planner_state_t go out unsigned) and published; a failure is counted and
// logged rate-limited (log_rate.hpp). No allocation: buffers are sized by the caller.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/async_log.hpp"
#include "common/log_rate.hpp"
#include "common/message_auth.hpp"
#include "common/obstacle_messages.hpp"
#include "common/receiver.hpp"
#include "common/sender.hpp"

namespace dmpfield::nodes {

class Publisher {
 public:
  // lcm and log outlive the publisher; key: null for unsigned messages.
  Publisher(lcm::LCM& lcm, AsyncLog& log, const char* program,
            std::shared_ptr<const MessageKey> key)
      : lcm_(lcm), log_(log), program_(program), key_(std::move(key)) {}
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  template <class Message>
  void publish(const char* channel, Message& message, std::vector<std::uint8_t>& buffer) {
    if constexpr (has_sender<Message>::value) stamp_.stamp(message);
    const int size = encode_signed(message, buffer.data(), static_cast<int>(buffer.size()), channel,
                                   key_.get(), key_ ? unix_utime_now() : 0);
    if (size < 0 || lcm_.publish(channel, buffer.data(), size) != 0) {
      if (should_log(++failures_)) {
        log_.print(stderr, "%s: publishing %s failed (%lld times)\n", program_, channel, failures_);
      }
    }
  }

  bool keyed() const { return key_ != nullptr; }
  const std::shared_ptr<const MessageKey>& key() const { return key_; }
  long long failures() const { return failures_; }

 private:
  lcm::LCM& lcm_;
  AsyncLog& log_;
  const char* program_;
  const std::shared_ptr<const MessageKey> key_;
  SenderStamp stamp_;
  long long failures_ = 0;
};

// One channel's outgoing message and its encoding buffer (sized by the caller once the message's
// arrays are: resize_buffer).
template <class Message>
class Outgoing {
 public:
  explicit Outgoing(std::string channel) : channel_(std::move(channel)) {}
  Message& message() { return message_; }
  const Message& message() const { return message_; }
  // extra: bytes beyond the message's current encoded size (a string that may grow).
  void resize_buffer(int extra = 0) { buffer_.resize(message_.getEncodedSize() + extra); }
  void publish(Publisher& bus) { bus.publish(channel_.c_str(), message_, buffer_); }

 private:
  const std::string channel_;
  Message message_{};
  std::vector<std::uint8_t> buffer_;
};

}  // namespace dmpfield::nodes
