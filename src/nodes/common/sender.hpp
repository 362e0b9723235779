// SPDX-License-Identifier: BSD-3-Clause
// Who sent a message: every IIWA_COMMAND, IIWA_STATUS, OBSTACLES and PLANNER_GOAL carries
// sender_id (drawn at random once per process start, nonzero) and sequence (1, 2, ... per
// sender). A receiver uses them to follow one source at a time (SourceLock) and to refuse
// replayed or reordered messages. They identify, they do not authenticate: without a key a process
// that copies another's sender_id and counts past its sequence is taken for it (docs/security.md,
// "Who may command the arm"); with a key the MAC covers both fields (message_auth.hpp).
#pragma once

#include <cstdint>
#include <string>

namespace dmpfield::nodes {

// A fresh nonzero id from the kernel's random source (getrandom), for one process run.
std::int64_t draw_sender_id();

// Stamps the messages a process sends: the same sender_id, sequence 1, 2, ...
class SenderStamp {
 public:
  SenderStamp() : id_(draw_sender_id()) {}
  explicit SenderStamp(std::int64_t id) : id_(id) {}

  template <class Message>
  void stamp(Message& msg) {
    msg.sender_id = id_;
    msg.sequence = ++sequence_;
  }
  std::int64_t id() const { return id_; }

 private:
  std::int64_t id_;
  std::int64_t sequence_ = 0;
};

enum class SourceVerdict {
  kAccepted,     // from the source followed (or a new source taken on)
  kOtherSender,  // from another sender while the followed one is live
  kReplay,       // sequence not above the last accepted from this sender
  kNoSender,     // sender_id 0: no identity
};

// The rejection log's names (log_rate.hpp) of the three refusals of a SourceLock for a message
// called `what`, in the order nodes::Rejections::reject_source counts them.
#define DMPFIELD_SOURCE_REFUSAL_NAMES(what) \
  what " from another sender", "replayed " what, what " without a sender id"

// "another sender (id 5, following id 9)", "replayed or reordered (sequence 3, last 7)", ...
std::string describe(SourceVerdict verdict, std::int64_t sender_id, std::int64_t sequence,
                     std::int64_t followed_id, std::int64_t last_sequence);

// The one source a receiver follows: the first sender of an accepted message is taken on; its
// messages are accepted while their sequence rises; messages from any other sender are refused
// until the followed one has sent nothing accepted for `release_after` seconds (a restarted
// process, with a new id, then takes over). No allocation.
class SourceLock {
 public:
  explicit SourceLock(double release_after) : release_after_(release_after) {}

  // now: the receiver's clock (s). Accepting updates the followed source and its last sequence
  // (check, then commit when accepted).
  SourceVerdict accept(std::int64_t sender_id, std::int64_t sequence, double now);
  // The verdict accept would give, changing nothing: a receiver with more checks to make (a
  // status's utime) commits only a message it uses, so that a refused message with a forged,
  // higher sequence cannot lock out the real sender's next ones.
  SourceVerdict check(std::int64_t sender_id, std::int64_t sequence, double now) const;
  // Follows sender_id from this message on. Precondition: check(...) gave kAccepted.
  void commit(std::int64_t sender_id, std::int64_t sequence, double now);

  // True when a source is followed and sent an accepted message within release_after of now.
  bool live(double now) const { return id_ != 0 && now - last_time_ <= release_after_; }
  void set_release_after(double seconds) { release_after_ = seconds; }
  std::int64_t id() const { return id_; }
  std::int64_t last_sequence() const { return sequence_; }

 private:
  double release_after_;
  std::int64_t id_ = 0;
  std::int64_t sequence_ = 0;
  double last_time_ = 0.0;
};

}  // namespace dmpfield::nodes
