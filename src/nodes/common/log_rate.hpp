// SPDX-License-Identifier: BSD-3-Clause
// Rate limits for log lines about repeated events (rejected messages, clamped commands), so that
// a flood of bad messages cannot fill the log, and never hides a rejection of a new kind or from
// a new sender:
// - should_log: the first kLogFirst occurrences of an event, then every kLogEvery-th;
// - RejectionLog: per kind of rejection and per sender, the first rejection of each (kind,
//   sender) pair is always logged, later ones as should_log of the kind's count allows; a summary
//   line with the exact count of each kind is due every period while anything was rejected since
//   the last summary.
// Nothing here allocates: the nodes call them from their handlers and loops.
#pragma once

#include <cstddef>
#include <cstdint>

namespace dmpfield::nodes {

inline constexpr long long kLogFirst = 5;     // the first occurrences are all logged
inline constexpr long long kLogEvery = 1000;  // then every kLogEvery-th one

// occurrence: 1 for the first event of its kind. True when that occurrence should be logged.
constexpr bool should_log(long long occurrence) {
  return occurrence <= kLogFirst || occurrence % kLogEvery == 0;
}

// The log limit for rejected messages of a node. Kinds are 0 .. kinds - 1, each with a short name
// for the summary ("second IIWA_STATUS source", ...). Fixed size, no allocation.
class RejectionLog {
 public:
  static constexpr int kMaxKinds = 32;
  static constexpr int kSenders = 16;  // distinct senders remembered per kind (then the oldest)
  static constexpr double kDefaultSummaryPeriod = 10.0;  // s

  // names: `kinds` strings that outlive the log (string literals). period: s between summaries.
  RejectionLog(const char* const* names, int kinds, double period = kDefaultSummaryPeriod);

  // Counts a rejection of `kind` from sender_id (0: unknown, e.g. a message that did not decode);
  // true when it is to be logged: the first of this kind from this sender, else should_log of the
  // kind's count.
  bool count(int kind, std::int64_t sender_id);
  long long total(int kind) const { return counts_[kind]; }
  long long total() const;  // every kind
  int kinds() const { return kinds_; }
  const char* name(int kind) const { return names_[kind]; }

  // True (at most once per period, the first call at or after `period` s of `now`'s clock) when
  // something was rejected since the last summary; marks the summary as given.
  bool summary_due(double now);
  // "12 no free slot, 1 id owned by another sender" for the kinds counted so far, in kind order,
  // into text (always NUL-terminated, cut at size); "none" when nothing was counted. Returns text.
  const char* summary(char* text, std::size_t size) const;

 private:
  const char* const* names_;
  int kinds_;
  double period_;
  long long counts_[kMaxKinds] = {};
  std::int64_t seen_[kMaxKinds][kSenders] = {};
  bool seen_used_[kMaxKinds][kSenders] = {};
  int next_[kMaxKinds] = {};
  long long summarised_ = 0;
  double last_summary_ = 0.0;
};

}  // namespace dmpfield::nodes
