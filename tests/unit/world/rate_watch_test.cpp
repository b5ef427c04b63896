#include "sextant/world/rate_watch.h"

#include <gtest/gtest.h>

namespace sextant::world {
namespace {

using std::chrono::microseconds;

/// Ticks `watch` `count` times `period` apart from `t`, returning what it said (the last
/// measured rate it reported) and advancing `t`.
std::optional<double> ticks(RateWatch& watch, RateWatch::Clock::time_point& t, int count,
                            microseconds period) {
  std::optional<double> said;
  for (int k = 0; k < count; ++k) {
    if (auto r = watch.tick(t)) said = r;
    t += period;
  }
  return said;
}

TEST(RateWatch, SaysNothingWhileTheRateIsHeld) {
  RateWatch watch(100.0);
  auto t = RateWatch::Clock::time_point{};
  EXPECT_FALSE(ticks(watch, t, 1000, microseconds(10000)));  // ten seconds at 100 Hz
}

TEST(RateWatch, SaysTheMeasuredRateAtTheEndOfTheFirstSecondThatFallsShort) {
  RateWatch watch(100.0);
  auto t = RateWatch::Clock::time_point{};
  // 60 Hz from the start: told at the end of the first second, with the rate measured.
  const auto said = ticks(watch, t, 70, microseconds(16667));
  ASSERT_TRUE(said);
  EXPECT_NEAR(*said, 60.0, 0.5);
  // Still short: not told again every second.
  EXPECT_FALSE(ticks(watch, t, 300, microseconds(16667)));
  // Held again, then short again: told again.
  EXPECT_FALSE(ticks(watch, t, 200, microseconds(10000)));
  const auto again = ticks(watch, t, 130, microseconds(12500));
  ASSERT_TRUE(again);
  // 80 Hz, over a window that may begin with the last ticks at 100 Hz.
  EXPECT_GT(*again, 79.5);
  EXPECT_LT(*again, RateWatch::kHeldShare * 100.0);
}

TEST(RateWatch, ToleratesAFewPercent) {
  RateWatch watch(100.0);
  auto t = RateWatch::Clock::time_point{};
  EXPECT_FALSE(ticks(watch, t, 500, microseconds(10300)));  // 97 Hz: held (95 % and up)
}

}  // namespace
}  // namespace sextant::world
