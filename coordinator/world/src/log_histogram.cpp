#include "sextant/world/log_histogram.h"

#include <algorithm>
#include <cmath>

#include "sextant/base/error.h"

namespace sextant::world {

LogHistogram::LogHistogram(double lowest, double highest, double relative_width)
    : lowest_(lowest), log_lowest_(std::log(lowest)), log_ratio_(std::log1p(relative_width)) {
  SEXTANT_DEMAND(lowest > 0.0 && highest > lowest && relative_width > 0.0);
  const double buckets = std::ceil((std::log(highest) - log_lowest_) / log_ratio_);
  counts_.assign(static_cast<size_t>(buckets), 0);
}

void LogHistogram::add(double value) {
  long k = 0;
  if (value > lowest_) k = static_cast<long>((std::log(value) - log_lowest_) / log_ratio_);
  k = std::clamp<long>(k, 0, static_cast<long>(counts_.size()) - 1);
  ++counts_[static_cast<size_t>(k)];
  ++count_;
}

double LogHistogram::quantile(double q) const {
  if (count_ == 0) return 0.0;
  const auto rank = static_cast<std::uint64_t>(
      std::clamp(std::ceil(q * static_cast<double>(count_)), 1.0, static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (size_t k = 0; k < counts_.size(); ++k) {
    seen += counts_[k];
    if (seen >= rank) return std::exp(log_lowest_ + (static_cast<double>(k) + 0.5) * log_ratio_);
  }
  return std::exp(log_lowest_ + (static_cast<double>(counts_.size()) - 0.5) * log_ratio_);
}

}  // namespace sextant::world
