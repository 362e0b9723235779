// SPDX-License-Identifier: BSD-3-Clause
#include "common/sender.hpp"

#include <sys/random.h>

#include <stdexcept>

namespace dmpfield::nodes {

std::int64_t draw_sender_id() {
  std::int64_t id = 0;
  while (id == 0) {
    if (getrandom(&id, sizeof(id), 0) != static_cast<ssize_t>(sizeof(id))) {
      throw std::runtime_error("getrandom failed: no sender id");
    }
  }
  return id;
}

std::string describe(SourceVerdict verdict, std::int64_t sender_id, std::int64_t sequence,
                     std::int64_t followed_id, std::int64_t last_sequence) {
  switch (verdict) {
    case SourceVerdict::kAccepted:
      return "ok";
    case SourceVerdict::kOtherSender:
      return "from another sender (id " + std::to_string(sender_id) + ") while following id " +
             std::to_string(followed_id);
    case SourceVerdict::kReplay:
      return "replayed or reordered (sender id " + std::to_string(sender_id) + ", sequence " +
             std::to_string(sequence) + " not above the last one's " +
             std::to_string(last_sequence) + ")";
    case SourceVerdict::kNoSender:
      return "sender_id 0: expected a nonzero sender id";
  }
  return "unknown";
}

SourceVerdict SourceLock::check(std::int64_t sender_id, std::int64_t sequence, double now) const {
  if (sender_id == 0) return SourceVerdict::kNoSender;
  if (sender_id != id_) {
    // The first source, or a new one after the followed one went quiet, is taken on.
    return live(now) ? SourceVerdict::kOtherSender : SourceVerdict::kAccepted;
  }
  return sequence <= sequence_ ? SourceVerdict::kReplay : SourceVerdict::kAccepted;
}

void SourceLock::commit(std::int64_t sender_id, std::int64_t sequence, double now) {
  if (sender_id != id_) id_ = sender_id;
  sequence_ = sequence;
  last_time_ = now;
}

SourceVerdict SourceLock::accept(std::int64_t sender_id, std::int64_t sequence, double now) {
  const SourceVerdict verdict = check(sender_id, sequence, now);
  if (verdict == SourceVerdict::kAccepted) commit(sender_id, sequence, now);
  return verdict;
}

}  // namespace dmpfield::nodes
