// One lockstep round (LockstepRound over Roster and LatestCommands): who is waited for, the one
// "answered" test, the claim, the deadline and the resend; and the realtime hold (CommandHold).
#include "sextant/world/lockstep_round.h"

#include <gtest/gtest.h>

#include "sextant/world/command_hold.h"

namespace sextant::world {
namespace {

constexpr std::uint64_t kRun = 1;
using std::chrono::milliseconds;

Roster ready_roster(int agents) {
  Roster roster(agents, kRun);
  for (int i = 0; i < agents; ++i) {
    StatusSample s;
    s.agent = i;
    s.run = kRun;
    s.state = AgentState::kReady;
    WriterId w{};
    w[0] = static_cast<std::uint8_t>(i);
    roster.on_status(s, w);
  }
  return roster;
}

Twist twist(double vx) {
  Twist t;
  t.v = Eigen::Vector2d(vx, 0.0);
  t.w = Eigen::VectorXd::Zero(1);
  return t;
}

TEST(LatestCommands, KeepsOnlyTheNewestAnswerAndAnsweredMeansThisRound) {
  LatestCommands latest(2);
  const auto now = Clock::now();
  EXPECT_FALSE(latest.answered(0, 0, 0));
  EXPECT_TRUE(latest.offer(0, 4, 0, twist(1.0), now));
  EXPECT_TRUE(latest.answered(0, 4, 0));
  EXPECT_FALSE(latest.answered(0, 4, 1));
  EXPECT_FALSE(latest.answered(0, 3, 0));
  EXPECT_FALSE(latest.offer(0, 4, 0, twist(2.0), now));  // repeated
  EXPECT_FALSE(latest.offer(0, 3, 3, twist(2.0), now));  // older
  EXPECT_EQ(latest.of(0).twist.v(0), 1.0);
  EXPECT_TRUE(latest.offer(0, 4, 1, twist(3.0), now));  // a later RK4 stage
  EXPECT_TRUE(latest.offer(0, 5, 0, twist(4.0), now));
  EXPECT_EQ(latest.of(0).step, 5);
  EXPECT_FALSE(latest.answered(1, 5, 0));
}

TEST(LockstepRound, CompleteOnceEveryExpectedLiveAgentAnswered) {
  Roster roster = ready_roster(3);
  LatestCommands latest(3);
  LockstepRound round(3, 5.0);
  const auto t0 = Clock::now();
  round.open(7, 0, {1, 0, 1}, t0);  // agent 1's answer cannot get through (a scripted fault)
  EXPECT_TRUE(round.is_open());
  EXPECT_FALSE(round.expects(1));
  EXPECT_FALSE(round.complete(roster, latest));
  EXPECT_EQ(round.silent(roster, latest), (std::vector<int>{0, 2}));
  latest.offer(0, 7, 0, twist(1.0), t0);
  latest.offer(2, 6, 0, twist(9.0), t0);  // an answer to the round before counts for nothing
  EXPECT_FALSE(round.complete(roster, latest));
  EXPECT_EQ(round.silent(roster, latest), (std::vector<int>{2}));
  // A lost agent is not waited for.
  WriterId w2{};
  w2[0] = 2;
  ASSERT_TRUE(roster.on_liveliness(w2, true, false));
  EXPECT_TRUE(round.complete(roster, latest));
  EXPECT_TRUE(round.silent(roster, latest).empty());
}

TEST(LockstepRound, OnlyOneCallerClaimsARound) {
  Roster roster = ready_roster(1);
  LatestCommands latest(1);
  LockstepRound round(1, 5.0);
  const auto t0 = Clock::now();
  round.open(0, 0, {1}, t0);
  EXPECT_FALSE(round.claim(roster, latest, false, t0));  // not complete
  latest.offer(0, 0, 0, twist(1.0), t0);
  EXPECT_TRUE(round.claim(roster, latest, false, t0));
  EXPECT_FALSE(round.is_open());
  EXPECT_FALSE(round.claim(roster, latest, false, t0));
  EXPECT_FALSE(round.claim(roster, latest, true, t0));  // closed: not even by force
}

TEST(LockstepRound, PastTheDeadlineTheSilentAgentMissedItAndIsNotWaitedForAgain) {
  Roster roster = ready_roster(2);
  LatestCommands latest(2);
  LockstepRound round(2, 0.5);
  RunStatistics stats(2);
  const auto t0 = Clock::now();
  round.open(3, 0, {1, 1}, t0);
  latest.offer(0, 3, 0, twist(2.5), t0);
  EXPECT_FALSE(round.past_deadline(t0 + milliseconds(499)));
  EXPECT_TRUE(round.past_deadline(t0 + milliseconds(500)));
  ASSERT_TRUE(round.claim(roster, latest, true, t0 + milliseconds(500)));
  std::vector<Twist> commands;
  const auto events = round.collect(latest, roster, stats, false, commands);
  ASSERT_EQ(commands.size(), 2u);
  EXPECT_EQ(commands[0].v(0), 2.5);   // exactly the answer
  EXPECT_EQ(commands[1].v.size(), 0);  // no answer: the agent does not move
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0]["event"], "deadline_missed");
  EXPECT_EQ(events[0]["agent"], 1);
  EXPECT_EQ(events[0]["step"], 3);
  EXPECT_EQ(stats.agent(1).deadline_missed, 1u);
  EXPECT_FALSE(roster.waited_for(1));
  // The next round does not wait for it; once it answers it is waited for again.
  round.open(4, 0, {1, 1}, t0 + milliseconds(600));
  latest.offer(0, 4, 0, twist(1.0), t0);
  EXPECT_TRUE(round.complete(roster, latest));
  ASSERT_TRUE(round.claim(roster, latest, false, t0));
  EXPECT_TRUE(round.collect(latest, roster, stats, false, commands).empty());
  EXPECT_EQ(stats.agent(1).missing, 1u);  // not waited for: missing, not another deadline
  EXPECT_TRUE(roster.answered(1, 4));
  EXPECT_TRUE(roster.waited_for(1));
}

TEST(LockstepRound, AStoppingRunBlamesNobody) {
  Roster roster = ready_roster(1);
  LatestCommands latest(1);
  LockstepRound round(1, 5.0);
  RunStatistics stats(1);
  round.open(0, 0, {1}, Clock::now());
  ASSERT_TRUE(round.claim(roster, latest, true, Clock::now()));
  std::vector<Twist> commands;
  EXPECT_TRUE(round.collect(latest, roster, stats, true, commands).empty());
  EXPECT_EQ(stats.agent(0).deadline_missed, 0u);
  EXPECT_TRUE(roster.waited_for(0));
}

TEST(LockstepRound, SilentAgentsAreSentAgainEveryResendPeriod) {
  LockstepRound round(1, 5.0);
  const auto t0 = Clock::now();
  round.open(0, 0, {1}, t0);
  EXPECT_FALSE(round.resend_due(t0 + LockstepRound::kResendPeriod - milliseconds(1)));
  EXPECT_TRUE(round.resend_due(t0 + LockstepRound::kResendPeriod));
  EXPECT_EQ(round.next_wake(), t0 + LockstepRound::kResendPeriod);
  const auto t1 = t0 + LockstepRound::kResendPeriod;
  round.resent(t1);
  EXPECT_FALSE(round.resend_due(t1));
  EXPECT_TRUE(round.resend_due(t1 + LockstepRound::kResendPeriod));
}

TEST(LockstepRound, SlowRoundsAreNotTakenForLostSamples) {
  // Rounds that take 25 ms (256 agents on two cores) complete by their answers: the resend
  // period grows to kResendRounds of them, so that busy agents are not sent their sample again
  // at 10 ms; a fast round afterwards brings it down again, never below kResendPeriod.
  Roster roster = ready_roster(1);
  LatestCommands latest(1);
  LockstepRound round(1, 5.0);
  auto t = Clock::now();
  for (long step = 0; step < 40; ++step) {
    round.open(step, 0, {1}, t);
    t += milliseconds(25);
    latest.offer(0, step, 0, twist(1.0), t);
    ASSERT_TRUE(round.claim(roster, latest, false, t));
  }
  EXPECT_NEAR(std::chrono::duration<double>(round.resend_period()).count(),
              LockstepRound::kResendRounds * 0.025, 0.002);
  round.open(40, 0, {1}, t);
  EXPECT_FALSE(round.resend_due(t + milliseconds(60)));
  EXPECT_TRUE(round.resend_due(t + milliseconds(80)));
  // A round ended by its deadline (force) says nothing of how long answers take.
  ASSERT_TRUE(round.claim(roster, latest, true, t + std::chrono::seconds(5)));
  EXPECT_LT(round.resend_period(), milliseconds(80));
  for (long step = 41; step < 200; ++step) {
    round.open(step, 0, {1}, t);
    t += milliseconds(1);
    latest.offer(0, step, 0, twist(1.0), t);
    ASSERT_TRUE(round.claim(roster, latest, false, t));
  }
  EXPECT_EQ(round.resend_period(), LockstepRound::kResendPeriod);
}

TEST(LockstepRound, TheExchangeTimesGoIntoTheStatistics) {
  Roster roster = ready_roster(1);
  LatestCommands latest(1);
  LockstepRound round(1, 5.0);
  RunStatistics stats(1);
  const auto t0 = Clock::now();
  round.open(0, 0, {1}, t0);
  round.published(t0 + std::chrono::microseconds(100));
  latest.offer(0, 0, 0, twist(1.0), t0);
  ASSERT_TRUE(round.claim(roster, latest, false, t0 + std::chrono::microseconds(400)));
  std::vector<Twist> commands;
  round.collect(latest, roster, stats, false, commands);
  const nlohmann::json fields = stats.summary_fields(1);
  EXPECT_NEAR(fields["exchange_us"].get<double>(), 400.0, 1e-6);
  EXPECT_NEAR(fields["publish_us"].get<double>(), 100.0, 1e-6);
  // Quantiles within half a bucket (0.25 %) of the value (LogHistogram).
  EXPECT_NEAR(fields["exchange_p50_us"].get<double>(), 400.0, 400.0 * 0.0025);
}

TEST(RunStatistics, ExchangeQuantilesLeaveOutTheSlowFirstRounds) {
  // Ten exchanges: three slow first rounds (5 ms) and seven of 1..7 ms / 10: the mean counts the
  // slow ones, the median (nearest rank) is the 5th smallest, the 90th percentile the 9th.
  RunStatistics stats(1);
  const auto t0 = Clock::now();
  const auto us = [](long n) { return std::chrono::microseconds(n); };
  for (int k = 0; k < 3; ++k) stats.exchange(t0, t0, t0 + us(5000));
  for (int k = 1; k <= 7; ++k) stats.exchange(t0, t0, t0 + us(100 * k));
  const nlohmann::json fields = stats.summary_fields(10);
  EXPECT_NEAR(fields["exchange_us"].get<double>(), (15000.0 + 2800.0) / 10, 1e-3);
  EXPECT_NEAR(fields["exchange_p50_us"].get<double>(), 500.0, 500.0 * 0.0025);
  EXPECT_NEAR(fields["exchange_p90_us"].get<double>(), 5000.0, 5000.0 * 0.0025);
  EXPECT_EQ(RunStatistics(1).summary_fields(0)["exchange_p50_us"].get<double>(), 0.0);
}

TEST(CommandHold, HoldsTheNewestCommandUntilItsMeasurementIsTooOld) {
  LatestCommands latest(3);
  CommandHold hold(0.1);  // max_command_age_s
  RunStatistics stats(3);
  const auto t0 = Clock::now();
  hold.sensing_sent(10, t0);
  hold.sensing_sent(11, t0 + milliseconds(10));
  latest.offer(0, 11, 0, twist(1.0), t0);  // answers the current step
  latest.offer(1, 10, 0, twist(2.0), t0);  // answers the step before: held, late
  std::vector<Twist> commands;
  hold.gather(latest, 11, t0 + milliseconds(20), stats, commands);
  ASSERT_EQ(commands.size(), 3u);
  EXPECT_EQ(commands[0].v(0), 1.0);
  EXPECT_EQ(commands[1].v(0), 2.0);
  EXPECT_EQ(commands[2].v.size(), 0);  // never answered
  EXPECT_EQ(stats.agent(0).late, 0u);
  EXPECT_EQ(stats.agent(1).late, 1u);
  EXPECT_EQ(stats.agent(2).missing, 1u);
  // 100 ms after step 10's sensing, agent 1's command ages out; agent 0's (step 11) not yet.
  hold.gather(latest, 12, t0 + milliseconds(101), stats, commands);
  EXPECT_EQ(commands[0].v(0), 1.0);
  EXPECT_EQ(commands[1].v.size(), 0);
  EXPECT_EQ(stats.agent(1).stale, 1u);
  const auto late = stats.close_window(100);
  ASSERT_EQ(late.size(), 2u);  // agents 0 (late at step 12) and 1
  EXPECT_EQ(late[1]["event"], "commands_late");
  EXPECT_EQ(late[1]["stale"], 1u);
  EXPECT_TRUE(stats.close_window(100).empty());  // a new window
}

TEST(CommandHold, ACommandForAStepNotYetSensedOrTooFarBackIsNotHeld) {
  LatestCommands latest(2);
  CommandHold hold(10.0);
  RunStatistics stats(2);
  const auto t0 = Clock::now();
  for (long k = 0; k <= CommandHold::kSentHistory + 5; ++k) hold.sensing_sent(k, t0);
  latest.offer(0, 0, 0, twist(1.0), t0);       // older than the history kept
  latest.offer(1, 100000, 0, twist(1.0), t0);  // a step the world never sensed
  std::vector<Twist> commands;
  hold.gather(latest, CommandHold::kSentHistory + 5, t0, stats, commands);
  EXPECT_EQ(commands[0].v.size(), 0);
  EXPECT_EQ(commands[1].v.size(), 0);
  EXPECT_EQ(stats.agent(0).missing, 1u);
  EXPECT_EQ(stats.agent(1).missing, 1u);
}

TEST(RunStatistics, TotalsAndSummaryFieldsAddUpThePerAgentCounts) {
  Roster roster = ready_roster(2);
  RunStatistics stats(2);
  stats.command_received(0, 0.001);
  stats.command_received(1, 0.003);
  stats.command_received(1, std::numeric_limits<double>::quiet_NaN());  // not a time
  stats.agent(0).late = 2;
  stats.agent(1).late = 3;
  stats.agent(1).missing = 4;
  for (int k = 0; k < 4; ++k) stats.reject(Rejection::kForeignSender);
  EXPECT_EQ(stats.reject(Rejection::kMalformed), 5u);
  stats.wall_s = 2.0;
  const nlohmann::json fields = stats.summary_fields(1000);
  EXPECT_EQ(fields["late_commands"], 5u);
  EXPECT_EQ(fields["missing_commands"], 4u);
  EXPECT_NEAR(fields["late_or_missing_fraction"].get<double>(), (5.0 + 4.0) / (2 * 1000), 1e-15);
  EXPECT_EQ(RunStatistics(2).summary_fields(0)["late_or_missing_fraction"], 0.0);
  EXPECT_EQ(fields["rejected_samples"], 5u);
  EXPECT_EQ(fields["rejections"], (nlohmann::json{{"malformed", 1}, {"foreign_sender", 4}}));
  EXPECT_NEAR(fields["step_wall_us"].get<double>(), 2000.0, 1e-9);
  EXPECT_NEAR(fields["agent_compute_us"].get<double>(), 1e6 * 0.004 / 3, 1e-9);
  const nlohmann::json totals = stats.command_totals(roster);
  EXPECT_EQ(totals["event"], "command_totals");
  EXPECT_EQ(totals["agents"][1]["commands"], 2u);
  EXPECT_EQ(totals["rejected"], 5u);
}

}  // namespace
}  // namespace sextant::world
