#pragma once
// The realtime clock's own check (docs/runtime.md, "The realtime clock"): the ticks it took per
// second of wall time, against the rate it was asked for.

#include <chrono>
#include <optional>

namespace sextant::world {

class RateWatch {
 public:
  using Clock = std::chrono::steady_clock;
  /// A window's rate below this share of the asked one is not held.
  static constexpr double kHeldShare = 0.95;
  /// Rates are measured over windows of this many seconds.
  static constexpr double kWindowSeconds = 1.0;

  explicit RateWatch(double rate_hz) : rate_hz_(rate_hz) {}

  /// One tick of the clock at `now` (the first starts the first window). At the end of a
  /// window, the rate it measured if that rate is not held while the window before held it
  /// (or it is the first window): the moment to say so. Otherwise nothing.
  std::optional<double> tick(Clock::time_point now);

 private:
  double rate_hz_;
  std::optional<Clock::time_point> window_start_;
  long ticks_ = 0;
  bool held_ = true;
};

}  // namespace sextant::world
