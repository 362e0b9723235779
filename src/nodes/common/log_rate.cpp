// SPDX-License-Identifier: BSD-3-Clause
#include "common/log_rate.hpp"

#include <cstdio>
#include <stdexcept>
#include <string>

namespace dmpfield::nodes {

RejectionLog::RejectionLog(const char* const* names, int kinds, double period)
    : names_(names), kinds_(kinds), period_(period) {
  if (kinds < 1 || kinds > kMaxKinds) {
    throw std::invalid_argument("RejectionLog: kinds = " + std::to_string(kinds) +
                                ": expected 1 .. " + std::to_string(kMaxKinds));
  }
}

bool RejectionLog::count(int kind, std::int64_t sender_id) {
  const long long n = ++counts_[kind];
  for (int s = 0; s < kSenders; ++s) {
    if (seen_used_[kind][s] && seen_[kind][s] == sender_id) return should_log(n);
  }
  seen_[kind][next_[kind]] = sender_id;
  seen_used_[kind][next_[kind]] = true;
  next_[kind] = (next_[kind] + 1) % kSenders;
  return true;
}

long long RejectionLog::total() const {
  long long sum = 0;
  for (int k = 0; k < kinds_; ++k) sum += counts_[k];
  return sum;
}

bool RejectionLog::summary_due(double now) {
  const long long sum = total();
  if (sum == summarised_ || now - last_summary_ < period_) return false;
  summarised_ = sum;
  last_summary_ = now;
  return true;
}

const char* RejectionLog::summary(char* text, std::size_t size) const {
  if (size == 0) return text;
  text[0] = '\0';
  std::size_t used = 0;
  for (int k = 0; k < kinds_ && used + 1 < size; ++k) {
    if (counts_[k] == 0) continue;
    const int n = std::snprintf(text + used, size - used, "%s%lld %s", used > 0 ? ", " : "",
                                counts_[k], names_[k]);
    if (n < 0) break;
    used += static_cast<std::size_t>(n);
  }
  if (used == 0) std::snprintf(text, size, "none");
  return text;
}

}  // namespace dmpfield::nodes
