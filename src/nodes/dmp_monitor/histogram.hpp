// SPDX-License-Identifier: BSD-3-Clause
// Percentiles of a stream of non-negative samples in fixed storage: a histogram of 1-unit bins
// (1 us for the monitor's timings) over [0, num_bins), one overflow bin above, and the exact
// maximum. Memory is allocated once, in the constructor; add() and percentile() allocate nothing.
#pragma once

#include <cstdint>
#include <vector>

namespace dmpfield::monitor {

class Histogram {
 public:
  // num_bins >= 1: bin b counts samples in [b, b + 1); samples >= num_bins go to the overflow bin.
  // Throws std::invalid_argument for num_bins < 1.
  explicit Histogram(int num_bins);

  // value: a sample >= 0 (negative and NaN samples are counted as 0).
  void add(double value);

  std::int64_t count() const { return count_; }
  double max() const { return max_; }  // 0 before any sample

  // An upper bound of the p-th percentile (0 < p <= 1) within one bin: the upper edge of the bin
  // holding the ceil(p * count())-th smallest sample, capped at max(); max() when that sample is
  // in the overflow bin. 0 before any sample.
  double percentile(double p) const;

 private:
  std::vector<std::int64_t> bins_;  // num_bins + 1 entries, the last is the overflow bin
  std::int64_t count_ = 0;
  double max_ = 0.0;
};

}  // namespace dmpfield::monitor
