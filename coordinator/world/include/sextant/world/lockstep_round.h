#pragma once
// One lockstep round of the world: the sensing of (step, stage) went out to the agents whose
// answer can get through (no scripted kill or drop keeps it away: `expected`), and the round
// is complete once every expected agent the roster waits for has answered. Sensing and command
// are best effort (docs/runtime.md), so the sensing of silent agents is written again every
// resend period (kResendPeriod, or kResendRounds typical exchanges when that is longer); past
// the deadline (runtime.step_timeout_s) the round completes without them.

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>
#include <vector>

#include "sextant/world/latest_commands.h"
#include "sextant/world/roster.h"
#include "sextant/world/run_statistics.h"

namespace sextant::world {

class LockstepRound {
 public:
  /// How long a round waits at least before the sensing of its silent agents goes out again.
  static constexpr std::chrono::milliseconds kResendPeriod{10};
  /// ... and at least this many typical exchanges: a round of 256 agents takes about 25 ms on
  /// two cores, and its agents are not silent at 10 ms but busy; sending them their sample
  /// again would make each answer twice (docs/performance.md, "Scale").
  static constexpr int kResendRounds = 3;

  LockstepRound(int agents, double step_timeout_s);

  /// Opens round (step, stage) at `now`; expected[i]: agent i's answer can reach the world.
  void open(long step, int stage, const std::vector<char>& expected, Clock::time_point now);
  /// The round's sensing is written (for the publish time).
  void published(Clock::time_point now) { published_ = now; }
  bool is_open() const { return open_; }
  long step() const { return step_; }
  int stage() const { return stage_; }
  bool expects(int agent) const { return expected_[agent] != 0; }

  /// Every expected agent the roster waits for has answered.
  bool complete(const Roster& roster, const LatestCommands& latest) const;
  /// The expected agents the roster waits for that have not answered (to send again).
  std::vector<int> silent(const Roster& roster, const LatestCommands& latest) const;
  /// Closes the open round if it is complete, or regardless when `force` (the deadline
  /// passed, or the run stops); true when this caller closed it and must now apply it.
  bool claim(const Roster& roster, const LatestCommands& latest, bool force,
             Clock::time_point now);

  /// Closes the open round unapplied (the run stops): no later answer claims it.
  void close() { open_ = false; }
  bool past_deadline(Clock::time_point now) const { return now >= deadline_; }
  bool resend_due(Clock::time_point now) const { return now >= resend_; }
  void resent(Clock::time_point now) { resend_ = now + resend_period(); }
  /// The current resend period: kResendPeriod or kResendRounds times the typical exchange (an
  /// exponential mean, weight 1/8, over the rounds completed by their answers).
  Clock::duration resend_period() const {
    return std::max<Clock::duration>(kResendPeriod, kResendRounds * typical_);
  }
  /// When the open round next needs attention: its resend or its deadline.
  Clock::time_point next_wake() const { return std::min(resend_, deadline_); }

  /// The commands of the closed round, one per agent (an empty twist for an agent without
  /// an answer). An expected agent the roster waited for that did not answer missed the
  /// deadline: not waited for again until it answers, counted, and an event returned; one not
  /// waited for (lost, or already unresponsive) counts as missing. `stopping`: the run ends,
  /// nobody is blamed. Records the exchange's times in `stats`.
  std::vector<nlohmann::json> collect(const LatestCommands& latest, Roster& roster,
                                      RunStatistics& stats, bool stopping,
                                      std::vector<Twist>& commands) const;

 private:
  double step_timeout_s_;
  std::vector<char> expected_;
  long step_ = -1;
  int stage_ = 0;
  bool open_ = false;
  Clock::time_point started_, published_, answered_, deadline_, resend_;
  Clock::duration typical_{0};
};

}  // namespace sextant::world
