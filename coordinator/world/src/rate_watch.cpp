#include "sextant/world/rate_watch.h"

namespace sextant::world {

std::optional<double> RateWatch::tick(Clock::time_point now) {
  if (!window_start_) {
    window_start_ = now;
    return std::nullopt;
  }
  ++ticks_;
  const double elapsed = std::chrono::duration<double>(now - *window_start_).count();
  if (elapsed < kWindowSeconds) return std::nullopt;
  const double measured = static_cast<double>(ticks_) / elapsed;
  window_start_ = now;
  ticks_ = 0;
  const bool held = measured >= kHeldShare * rate_hz_;
  // Said when the clock first falls short and again each time it falls short after having
  // held: a run that never keeps up is not told so every second.
  const bool say = !held && held_;
  held_ = held;
  if (say) return measured;
  return std::nullopt;
}

}  // namespace sextant::world
