#pragma once
// What the world counts over a run, per agent and in all, and the fields they give
// summary.json and the command_totals event (docs/runtime.md).

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "sextant/world/latest_commands.h"
#include "sextant/world/log_histogram.h"
#include "sextant/world/roster.h"

namespace sextant::world {

/// Why the world refused a sample (summary.json "rejections").
enum class Rejection {
  kMalformed,      // could not be read: sizes, NaN, an unknown state
  kUnknownAgent,   // names no agent of the run
  kForeignRun,     // another run's
  kForeignSender,  // written by a participant that is not the agent it names
};
const char* rejection_name(Rejection cause);

struct AgentCounts {
  std::uint64_t commands = 0;         // answers received
  std::uint64_t late = 0;             // realtime: a command held from an earlier step applied
  std::uint64_t stale = 0;            // realtime: the held command too old to apply
  std::uint64_t missing = 0;          // no command to apply
  std::uint64_t deadline_missed = 0;  // lockstep: did not answer a round in time
  std::uint64_t window_late = 0, window_stale = 0;  // since the last commands_late event
};

class RunStatistics {
 public:
  explicit RunStatistics(int agents) : agents_(static_cast<size_t>(agents)) {}

  AgentCounts& agent(int i) { return agents_[i]; }
  const AgentCounts& agent(int i) const { return agents_[i]; }

  /// An answer received, with the compute time the agent reported (ignored unless finite
  /// and >= 0).
  void command_received(int agent, double compute_time_s);
  /// One lockstep exchange: sensing out at `started`, written by `published`, the last answer
  /// (or the deadline) at `answered`.
  void exchange(Clock::time_point started, Clock::time_point published,
                Clock::time_point answered);
  /// The commands_late events of the window that ends now (one per agent that had late or
  /// stale commands in it, over `steps` steps), and a new window.
  std::vector<nlohmann::json> close_window(long steps);

  /// A sample refused; returns how many were refused in all.
  std::uint64_t reject(Rejection cause);
  std::uint64_t rejected() const { return rejected_; }
  std::uint64_t resent = 0;    // sensing samples written again (lockstep)
  std::uint64_t overruns = 0;  // realtime ticks that fell behind by more than a tick
  double startup_s = 0.0;
  double wall_s = 0.0;

  /// command_totals: per agent counts (and what each agent rejected, from its status).
  nlohmann::json command_totals(const Roster& roster) const;
  /// The summary.json fields of the run's counts and timings, after `steps` steps.
  nlohmann::json summary_fields(long steps) const;

 private:
  std::vector<AgentCounts> agents_;
  std::uint64_t rejected_ = 0;
  std::map<Rejection, std::uint64_t> rejections_;
  double agent_compute_s_ = 0.0;
  double exchange_s_ = 0.0;
  double publish_s_ = 0.0;
  LogHistogram exchange_times_s_;  // every exchange, for the quantiles, in fixed memory
  long exchanges_ = 0;
};

}  // namespace sextant::world
