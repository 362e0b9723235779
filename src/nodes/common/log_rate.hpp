// Rate limit for log lines about repeated events (rejected messages, clamped commands).
#pragma once

namespace dmpfield::nodes {

inline constexpr long long kLogFirst = 5;     // the first occurrences are all logged
inline constexpr long long kLogEvery = 1000;  // then every kLogEvery-th one

// occurrence: 1 for the first event of its kind. True when that occurrence should be logged.
constexpr bool should_log(long long occurrence) {
  return occurrence <= kLogFirst || occurrence % kLogEvery == 0;
}

}  // namespace dmpfield::nodes
