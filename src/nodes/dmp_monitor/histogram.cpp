// SPDX-License-Identifier: BSD-3-Clause
#include "dmp_monitor/histogram.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dmpfield::monitor {

Histogram::Histogram(int num_bins) {
  if (num_bins < 1) {
    throw std::invalid_argument("Histogram num_bins = " + std::to_string(num_bins) +
                                ": expected >= 1");
  }
  bins_.assign(static_cast<std::size_t>(num_bins) + 1, 0);
}

void Histogram::add(double value) {
  const double sample = value > 0.0 ? value : 0.0;
  const auto num_bins = static_cast<double>(bins_.size() - 1);
  const std::size_t bin = sample < num_bins ? static_cast<std::size_t>(sample) : bins_.size() - 1;
  ++bins_[bin];
  ++count_;
  max_ = std::max(max_, sample);
}

double Histogram::percentile(double p) const {
  if (count_ == 0) return 0.0;
  const auto rank = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::ceil(p * static_cast<double>(count_))));
  std::int64_t seen = 0;
  for (std::size_t b = 0; b + 1 < bins_.size(); ++b) {
    seen += bins_[b];
    if (seen >= rank) return std::min(static_cast<double>(b + 1), max_);
  }
  return max_;
}

}  // namespace dmpfield::monitor
