#include "common/sender.hpp"

#include <sys/random.h>

#include <stdexcept>

#include "common/log_rate.hpp"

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

SourceVerdict SourceLock::accept(std::int64_t sender_id, std::int64_t sequence, double now) {
  if (sender_id == 0) return SourceVerdict::kNoSender;
  if (sender_id != id_) {
    if (live(now)) return SourceVerdict::kOtherSender;
    id_ = sender_id;  // the first source, or a new one after the followed one went quiet
  } else if (sequence <= sequence_) {
    return SourceVerdict::kReplay;
  }
  sequence_ = sequence;
  last_time_ = now;
  return SourceVerdict::kAccepted;
}

bool RejectionLog::count(int kind, std::int64_t sender_id) {
  const long long n = ++counts_[kind];
  for (std::int64_t seen : seen_[kind]) {
    if (seen == sender_id) return should_log(n);
  }
  seen_[kind][next_[kind]] = sender_id;
  next_[kind] = (next_[kind] + 1) % kSenders;
  return true;
}

bool RejectionLog::summary_due(double now) {
  long long sum = 0;
  for (long long c : counts_) sum += c;
  if (sum == summarised_ || now - last_summary_ < kSummaryPeriod) return false;
  summarised_ = sum;
  last_summary_ = now;
  return true;
}

}  // namespace dmpfield::nodes
