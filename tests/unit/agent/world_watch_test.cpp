#include "world_watch.h"

#include <gtest/gtest.h>

namespace sextant::agent {
namespace {

using Clock = WorldWatch::Clock;
using Verdict = WorldWatch::Verdict;
using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr double kTimeout = 30.0;

TEST(WorldWatch, ServesWhileStartingAndMatched) {
  WorldWatch watch(kTimeout);
  const Clock::time_point t0{};
  EXPECT_EQ(watch.verdict(t0 + seconds(100)), Verdict::kServe);  // nothing matched yet
  watch.matched(0, t0);  // an unmatch before any match says nothing
  EXPECT_EQ(watch.verdict(t0 + seconds(100)), Verdict::kServe);
  watch.matched(1, t0);
  EXPECT_EQ(watch.verdict(t0 + seconds(100)), Verdict::kServe);
}

TEST(WorldWatch, GoodbyeLeavesAtOnce) {
  // A world that ends: it says finished while its writers are still matched, then they
  // go, then its participant leaves (REMOVED); the first of these is enough.
  WorldWatch watch(kTimeout);
  const Clock::time_point t0{};
  watch.matched(1, t0);
  watch.said_goodbye();
  EXPECT_EQ(watch.verdict(t0), Verdict::kLeft);
  watch.matched(1, t0);  // a late match event does not undo it
  EXPECT_EQ(watch.verdict(t0), Verdict::kLeft);

  WorldWatch unmatched_first(kTimeout);
  unmatched_first.matched(1, t0);
  unmatched_first.matched(0, t0 + seconds(5));
  EXPECT_EQ(unmatched_first.verdict(t0 + seconds(5)), Verdict::kServe);  // the goodbye follows
  unmatched_first.said_goodbye();
  EXPECT_EQ(unmatched_first.verdict(t0 + seconds(5)), Verdict::kLeft);
  EXPECT_FALSE(unmatched_first.cut_off());
}

TEST(WorldWatch, GoodbyeAfterALeaseDropLeaves) {
  // The world's lease expired, then its goodbye arrived after all: gone, not cut off.
  WorldWatch watch(kTimeout);
  const Clock::time_point t0{};
  watch.matched(1, t0);
  watch.matched(0, t0);
  watch.participant_dropped(t0);
  ASSERT_TRUE(watch.cut_off());
  watch.said_goodbye();
  EXPECT_FALSE(watch.cut_off());
  EXPECT_EQ(watch.verdict(t0), Verdict::kLeft);
}

TEST(WorldWatch, WriterGoneWithoutGoodbyeLeavesAfterTheGrace) {
  // The participant's goodbye lost on a lossy link: the writer's removal alone is enough.
  WorldWatch watch(kTimeout);
  const Clock::time_point t0{};
  watch.matched(1, t0);
  watch.matched(0, t0);
  EXPECT_EQ(watch.verdict(t0 + WorldWatch::kGoodbyeGrace - milliseconds(1)), Verdict::kServe);
  EXPECT_EQ(watch.verdict(t0 + WorldWatch::kGoodbyeGrace), Verdict::kLeft);
}

TEST(WorldWatch, LeaseDropWaitsForTheWorldToComeBack) {
  // A partition: the world's participant is dropped by its lease (its writers unmatched first),
  // the agent serves on, and the world matches again when the link heals.
  WorldWatch watch(kTimeout);
  const Clock::time_point t0{};
  watch.matched(1, t0);
  watch.matched(0, t0 + seconds(3));
  watch.participant_dropped(t0 + seconds(3));
  EXPECT_TRUE(watch.cut_off());
  EXPECT_EQ(watch.verdict(t0 + seconds(10)), Verdict::kServe);  // past the goodbye grace
  watch.matched(1, t0 + seconds(12));
  EXPECT_FALSE(watch.cut_off());
  EXPECT_EQ(watch.verdict(t0 + seconds(100)), Verdict::kServe);
  // Cut off again later: the wait counts from the new drop.
  watch.matched(0, t0 + seconds(200));
  watch.participant_dropped(t0 + seconds(200));
  EXPECT_EQ(watch.verdict(t0 + seconds(229)), Verdict::kServe);
  EXPECT_EQ(watch.verdict(t0 + seconds(231)), Verdict::kLostForGood);
}

TEST(WorldWatch, LeaseDropForLongerThanTheTimeoutIsLostForGood) {
  WorldWatch watch(kTimeout);
  const Clock::time_point t0{};
  watch.matched(1, t0);
  watch.matched(0, t0);
  watch.participant_dropped(t0);
  EXPECT_EQ(watch.verdict(t0 + seconds(30)), Verdict::kServe);
  EXPECT_EQ(watch.verdict(t0 + seconds(31)), Verdict::kLostForGood);
}

TEST(WorldWatch, ASilentWorldIsCutOffWhileItsWritersStayMatched) {
  // Participants have no lease: in a partition the world's writers stay matched, and only its
  // spec writer's liveliness lapses. The agent serves on, takes the world back when it is heard
  // again, and gives up after the timeout.
  WorldWatch watch(kTimeout);
  const Clock::time_point t0{};
  watch.matched(1, t0);
  watch.world_silent(t0 + seconds(3));
  EXPECT_TRUE(watch.cut_off());
  EXPECT_EQ(watch.verdict(t0 + seconds(30)), Verdict::kServe);
  watch.world_heard();
  EXPECT_FALSE(watch.cut_off());
  EXPECT_EQ(watch.verdict(t0 + seconds(100)), Verdict::kServe);

  watch.world_silent(t0 + seconds(100));
  watch.world_silent(t0 + seconds(120));  // still the same silence: counted from its start
  EXPECT_EQ(watch.verdict(t0 + seconds(100) + seconds(29)), Verdict::kServe);
  EXPECT_EQ(watch.verdict(t0 + seconds(100) + seconds(31)), Verdict::kLostForGood);
  watch.said_goodbye();  // the end of the run after all: gone, not lost
  EXPECT_FALSE(watch.cut_off());
  EXPECT_EQ(watch.verdict(t0 + seconds(200)), Verdict::kLeft);
}

TEST(WorldWatch, ResetForgetsTheWorldBefore) {
  WorldWatch watch(kTimeout);
  const Clock::time_point t0{};
  watch.matched(1, t0);
  watch.matched(0, t0);
  watch.said_goodbye();
  ASSERT_EQ(watch.verdict(t0), Verdict::kLeft);
  watch.reset();  // a new run's spec
  EXPECT_EQ(watch.verdict(t0 + seconds(100)), Verdict::kServe);
}

}  // namespace
}  // namespace sextant::agent
