// What the world's handling of a command costs beside the middleware (issue 20, "the floor at
// 256"), counted by this program's malloc: the command decoded as the DDS
// transport decodes it (into the storage of the command it replaces), kept as the agent's
// newest (LatestCommands), collected for a lockstep round (LockstepRound) and held for a
// realtime tick (CommandHold). In steady state none of it allocates, as the bare fan-out's
// answer callback (a step and an agent read off the sample, under its lock) allocates nothing.
// The decode the world made before (a fresh twist per command) is counted beside it.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "sextant/dds/convert.h"
#include "sextant/world/command_hold.h"
#include "sextant/world/latest_commands.h"
#include "sextant/world/lockstep_round.h"
#include "sextant/world/roster.h"
#include "sextant/world/run_statistics.h"

#include "support/counting_malloc.h"

namespace sextant::world {
namespace {

using sextant::testing::allocations_of;

constexpr int kAgents = 64;

msg::Command command_of(int agent, long step) {
  Twist twist;
  twist.v = Eigen::Vector3d(0.1 * agent, -0.2, 0.3);
  twist.w = Eigen::Vector3d(0.01, 0.02 * agent, -0.03);
  return dds::to_message(agent, 1, step, 0, twist, 1e-5);
}

TEST(WorldAllocations, ACommandAllocatesNothingInSteadyState) {
  if (!SEXTANT_COUNTS_ALLOCATIONS) GTEST_SKIP() << "not counted under AddressSanitizer (it keeps its own malloc)";
  std::vector<msg::Command> commands;
  for (int i = 0; i < kAgents; ++i) commands.push_back(command_of(i, 0));
  LatestCommands latest(kAgents);
  Roster roster(kAgents, 1);
  RunStatistics stats(kAgents);
  LockstepRound round(kAgents, 1.0);
  CommandHold hold(0.5);
  const std::vector<char> expected(kAgents, 1);
  std::vector<Twist> applied;
  Twist scratch;  // the transport's command buffer of its receive thread
  const Clock::time_point t0 = Clock::now();

  // One lockstep round and one realtime tick of every agent's command at `step`.
  auto round_of = [&](long step) {
    const Clock::time_point now = t0 + std::chrono::milliseconds(step);
    round.open(step, 0, expected, now);
    hold.sensing_sent(step, now);
    for (int i = 0; i < kAgents; ++i) {
      commands[i].step(step);
      dds::twist_from_message(commands[i], 3, scratch);
      EXPECT_TRUE(latest.offer(i, step, 0, std::move(scratch), now));
      stats.command_received(i, commands[i].compute_time_s());
    }
    EXPECT_TRUE(round.claim(roster, latest, true, now));
    EXPECT_TRUE(round.collect(latest, roster, stats, true, applied).empty());
    hold.gather(latest, step, now, stats, applied);
  };
  for (long step = 1; step <= 3; ++step) round_of(step);  // every buffer takes its shape
  const int rounds = 200;
  const long sextant = allocations_of([&] {
    for (long step = 4; step < 4 + rounds; ++step) round_of(step);
  });
  // The doubles of the newest command, applied.
  EXPECT_EQ(applied[5].v, dds::twist_from_message(commands[5], 3).v);
  EXPECT_EQ(applied[5].w, dds::twist_from_message(commands[5], 3).w);

  // Before: a fresh twist per command, moved into the newest.
  long step = 1000;
  const long before = allocations_of([&] {
    for (int r = 0; r < rounds; ++r, ++step) {
      for (int i = 0; i < kAgents; ++i) {
        commands[i].step(step);
        latest.offer(i, step, 0, dds::twist_from_message(commands[i], 3), t0);
      }
    }
  });
  const double per_command = static_cast<double>(sextant) / (rounds * kAgents);
  const double per_command_before = static_cast<double>(before) / (rounds * kAgents);
  std::printf("allocations per command (decode, newest, round, tick), %d agents: world %.2f "
              "(before %.2f)\n",
              kAgents, per_command, per_command_before);
  EXPECT_EQ(sextant, 0);
  EXPECT_GT(before, 0);  // the counter sees allocations where there are some
}

TEST(WorldAllocations, TheSwappedStorageStillCarriesEveryAgentsOwnCommand) {
  // offer() swaps: the buffer handed back is the replaced command's; what is held is the new.
  LatestCommands latest(2);
  Twist scratch;
  dds::twist_from_message(command_of(0, 1), 3, scratch);
  ASSERT_TRUE(latest.offer(0, 1, 0, std::move(scratch), Clock::now()));
  dds::twist_from_message(command_of(1, 1), 3, scratch);
  ASSERT_TRUE(latest.offer(1, 1, 0, std::move(scratch), Clock::now()));
  dds::twist_from_message(command_of(0, 2), 3, scratch);
  ASSERT_TRUE(latest.offer(0, 2, 0, std::move(scratch), Clock::now()));
  EXPECT_EQ(latest.of(0).twist.v, dds::twist_from_message(command_of(0, 2), 3).v);
  EXPECT_EQ(latest.of(1).twist.v, dds::twist_from_message(command_of(1, 1), 3).v);
  EXPECT_EQ(latest.of(1).twist.w, dds::twist_from_message(command_of(1, 1), 3).w);
  // An older answer keeps nothing and leaves the held command alone.
  dds::twist_from_message(command_of(1, 0), 3, scratch);
  EXPECT_FALSE(latest.offer(1, 0, 0, std::move(scratch), Clock::now()));
  EXPECT_EQ(latest.of(1).twist.w, dds::twist_from_message(command_of(1, 1), 3).w);
}

}  // namespace
}  // namespace sextant::world
