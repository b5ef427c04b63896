#pragma once
// Quantiles of a run's durations in fixed memory: counts in buckets of constant relative width,
// so that a run of 10^6 steps holds what a run of 10 holds (docs/reliability.md, "Memory over
// long runs"), and adding a value neither allocates nor takes a lock.

#include <cstdint>
#include <vector>

namespace sextant::world {

class LogHistogram {
 public:
  /// Values in [lowest, highest] fall in buckets [lowest r^k, lowest r^(k+1)) with
  /// r = 1 + relative_width; smaller and larger ones in the first and the last.
  LogHistogram(double lowest = 1e-7, double highest = 1e3, double relative_width = 0.005);

  void add(double value);
  std::uint64_t count() const { return count_; }
  /// The q-quantile by nearest rank (the ceil(q n)-th smallest value), as the geometric middle
  /// of its bucket: within relative_width / 2 of the true value (values in range); 0 when
  /// empty.
  double quantile(double q) const;

 private:
  double lowest_;
  double log_lowest_;
  double log_ratio_;
  std::vector<std::uint64_t> counts_;  // sized once, at construction
  std::uint64_t count_ = 0;
};

}  // namespace sextant::world
