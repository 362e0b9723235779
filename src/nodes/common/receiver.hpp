// SPDX-License-Identifier: BSD-3-Clause
// The one receiving path of the nodes: every subscribed channel's bytes go through a Receiver,
// which authenticates them (MAC, freshness: message_auth.hpp, with a key), decodes them within
// bounds and checks their values (message_checks.hpp), and checks the sender's sequence; a
// message that passes is handed over typed, any other is rejected: counted by its reason in the
// node's Rejections, logged rate-limited (log_rate.hpp) with that reason, and never applied.
// What a node checks after that (the source it follows, utimes, goal reach, obstacle entries) it
// rejects through the same Rejections, so every refusal of a node is counted and logged alike:
//   "<program>: <verb> <channel>: <reason> (N of this kind, M <verb> so far)".
// Nothing here allocates after construction except the text of a line that is logged.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>

#include "common/async_log.hpp"
#include "common/log_rate.hpp"
#include "common/message_auth.hpp"
#include "common/message_checks.hpp"
#include "common/sender.hpp"

namespace dmpfield::nodes {

// A count of refused messages and the word the log gives them ("rejected", "ignored").
struct RefusalCount {
  long long value = 0;
  const char* verb = "rejected";
};

// A node's rejection log: the kinds it refuses (names[kinds], string literals; the
// authentication faults from auth_first on, kAuthKinds of them) and its program name.
class Rejections {
 public:
  Rejections(AsyncLog& log, const char* program, const char* const* names, int kinds,
             int auth_first)
      : log_(log), program_(program), auth_first_(auth_first), kinds_(names, kinds) {}
  Rejections(const Rejections&) = delete;
  Rejections& operator=(const Rejections&) = delete;

  // A refused message (or obstacle entry) of `kind` from sender_id (0: unknown), counted in
  // `count`. reason() gives the log text; it is only called (and allocates) when the line is
  // logged.
  template <class Reason>
  void reject(const char* channel, int kind, std::int64_t sender_id, RefusalCount& count,
              Reason reason) {
    ++count.value;
    if (kinds_.count(kind, sender_id)) {
      log_.print(stderr, "%s: %s %s: %s (%lld of this kind, %lld %s so far)\n", program_,
                 count.verb, channel, reason().c_str(), kinds_.total(kind), count.value,
                 count.verb);
    }
  }
  // A message that failed authentication or its sender's sequence: kind auth_first + the fault.
  void reject_auth(const char* channel, const AuthCheck& check, RefusalCount& count) {
    ++count.value;
    log_auth_rejection(log_, kinds_, auth_first_, program_, channel, check, count.value);
  }
  // A message a SourceLock refused (`verdict` not kAccepted): kind first_kind + 0 (another
  // sender), + 1 (replayed), + 2 (no sender id).
  void reject_source(const char* channel, int first_kind, SourceVerdict verdict,
                     std::int64_t sender_id, std::int64_t sequence, const SourceLock& lock,
                     RefusalCount& count) {
    const int kind = first_kind + (verdict == SourceVerdict::kOtherSender ? 0
                                   : verdict == SourceVerdict::kReplay    ? 1
                                                                          : 2);
    reject(channel, kind, sender_id, count,
           [&] { return describe(verdict, sender_id, sequence, lock.id(), lock.last_sequence()); });
  }

  RejectionLog& kinds() { return kinds_; }
  const RejectionLog& kinds() const { return kinds_; }
  AsyncLog& log() { return log_; }
  const char* program() const { return program_; }

 private:
  AsyncLog& log_;
  const char* program_;
  int auth_first_;
  RejectionLog kinds_;
};

// Decoding within bounds, one overload per received type (message_checks.hpp); `joints` is the
// arm's joint count (unused for the operators' messages).
inline MessageCheck decode_message(const void* data, int size, int joints, iiwa_status_t& msg) {
  return receive_iiwa_status(data, size, joints, msg);
}
inline MessageCheck decode_message(const void* data, int size, int joints, iiwa_command_t& msg) {
  return receive_iiwa_command(data, size, joints, msg);
}
inline MessageCheck decode_message(const void* data, int size, int, obstacles_t& msg) {
  return receive_obstacles(data, size, msg);
}
inline MessageCheck decode_message(const void* data, int size, int, planner_goal_t& msg) {
  return receive_planner_goal(data, size, msg);
}
inline MessageCheck decode_message(const void* data, int size, int joints,
                                   ::drake::lcmt_iiwa_status& msg) {
  return receive_drake_iiwa_status(data, size, joints, msg);
}
inline MessageCheck decode_message(const void* data, int size, int joints,
                                   ::drake::lcmt_iiwa_command& msg) {
  return receive_drake_iiwa_command(data, size, joints, msg);
}

// The arm's messages share their channel names with the other protocol's: their refusals name
// the type a message of the other protocol was (describe_received).
template <class Message>
inline constexpr bool kArmMessage =
    std::is_same_v<Message, iiwa_status_t> || std::is_same_v<Message, iiwa_command_t> ||
    std::is_same_v<Message, ::drake::lcmt_iiwa_status> ||
    std::is_same_v<Message, ::drake::lcmt_iiwa_command>;

// Messages with a sender and a sequence (the project's; Drake's carry neither, nor a MAC).
template <class Message, class = void>
struct has_sender : std::false_type {};
template <class Message>
struct has_sender<Message, std::void_t<decltype(Message::sender_id)>> : std::true_type {};

// The receiving path of one channel: authenticate -> decode (bounded) and check -> the sender's
// sequence -> the typed message. The message's arrays are reserved by the caller (message()).
template <class Message>
class Receiver {
 public:
  // invalid_kind: the kind of an undecodable or invalid message; count: where its refusals (and
  // authentication refusals) count. key: null for unkeyed; sequence_without_key: check the
  // sequence per sender without a key too (MessageVerifier).
  Receiver(Rejections& rejections, std::string channel, RefusalCount& count, int invalid_kind,
           std::shared_ptr<const MessageKey> key, bool sequence_without_key, int joints = 0)
      : rejections_(rejections),
        channel_(std::move(channel)),
        count_(count),
        invalid_kind_(invalid_kind),
        joints_(joints),
        verifier_(std::move(key), sequence_without_key) {}
  Receiver(const Receiver&) = delete;
  Receiver& operator=(const Receiver&) = delete;

  // The message when it passes every check, else null (rejected, counted and logged).
  // receipt_utime: us since the Unix epoch, when it arrived (freshness of a signed message).
  const Message* receive(const void* data, int size, std::int64_t receipt_utime) {
    const AuthCheck auth = verifier_.authenticate(channel(), data, size, receipt_utime);
    if (!auth.ok()) {
      rejections_.reject_auth(channel(), auth, count_);
      return nullptr;
    }
    const MessageCheck check = decode_message(data, size, joints_, message_);
    if (!check.ok()) {
      reject(invalid_kind_, 0, [&] {
        return kArmMessage<Message> ? describe_received(check, data, size) : describe(check);
      });
      return nullptr;
    }
    if constexpr (has_sender<Message>::value) {
      const AuthCheck sequence =
          verifier_.accept_sequence(message_.sender_id, message_.sequence, receipt_utime);
      if (!sequence.ok()) {
        rejections_.reject_auth(channel(), sequence, count_);
        return nullptr;
      }
    }
    return &message_;
  }

  // A refusal of this channel's message after receive() (the node's own checks), counted in the
  // channel's count.
  template <class Reason>
  void reject(int kind, std::int64_t sender_id, Reason reason) {
    rejections_.reject(channel(), kind, sender_id, count_, reason);
  }
  template <class Reason>
  void reject(int kind, std::int64_t sender_id, RefusalCount& count, Reason reason) {
    rejections_.reject(channel(), kind, sender_id, count, reason);
  }
  void reject_source(int first_kind, SourceVerdict verdict, const SourceLock& lock) {
    rejections_.reject_source(channel(), first_kind, verdict, message_.sender_id, message_.sequence,
                              lock, count_);
  }

  const char* channel() const { return channel_.c_str(); }
  Message& message() { return message_; }
  const Message& message() const { return message_; }

 private:
  Rejections& rejections_;
  const std::string channel_;
  RefusalCount& count_;
  const int invalid_kind_;
  const int joints_;
  MessageVerifier verifier_;
  Message message_{};
};

}  // namespace dmpfield::nodes
