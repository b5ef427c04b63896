#include "sextant/world/lockstep_round.h"

#include <spdlog/spdlog.h>

namespace sextant::world {

LockstepRound::LockstepRound(int agents, double step_timeout_s)
    : step_timeout_s_(step_timeout_s), expected_(static_cast<size_t>(agents), 1) {}

void LockstepRound::open(long step, int stage, const std::vector<char>& expected,
                         Clock::time_point now) {
  step_ = step;
  stage_ = stage;
  expected_ = expected;
  open_ = true;
  started_ = published_ = answered_ = now;
  deadline_ = now + std::chrono::duration_cast<Clock::duration>(
                        std::chrono::duration<double>(step_timeout_s_));
  resend_ = now + resend_period();
}

bool LockstepRound::complete(const Roster& roster, const LatestCommands& latest) const {
  for (int i = 0; i < latest.agents(); ++i) {
    if (expected_[i] && roster.waited_for(i) && !latest.answered(i, step_, stage_)) return false;
  }
  return true;
}

std::vector<int> LockstepRound::silent(const Roster& roster, const LatestCommands& latest) const {
  std::vector<int> agents;
  for (int i = 0; i < latest.agents(); ++i) {
    if (expected_[i] && roster.waited_for(i) && !latest.answered(i, step_, stage_)) {
      agents.push_back(i);
    }
  }
  return agents;
}

bool LockstepRound::claim(const Roster& roster, const LatestCommands& latest, bool force,
                          Clock::time_point now) {
  if (!open_ || (!force && !complete(roster, latest))) return false;
  open_ = false;
  answered_ = now;
  if (!force) {
    const Clock::duration took = answered_ - started_;
    typical_ = typical_.count() == 0 ? took : typical_ - typical_ / 8 + took / 8;
  }
  return true;
}

std::vector<nlohmann::json> LockstepRound::collect(const LatestCommands& latest, Roster& roster,
                                                   RunStatistics& stats, bool stopping,
                                                   std::vector<Twist>& commands) const {
  std::vector<nlohmann::json> events;
  commands.resize(static_cast<size_t>(latest.agents()));
  for (int i = 0; i < latest.agents(); ++i) {
    if (latest.answered(i, step_, stage_)) {
      commands[i] = latest.of(i).twist;  // exactly the doubles AgentController::command gave
      continue;
    }
    commands[i] = Twist();  // empty twist: the agent does not move
    if (!expected_[i]) continue;  // a scripted fault keeps its answer from the world
    if (roster.waited_for(i) && !stopping) {
      roster.mark_unresponsive(i);  // do not wait for it again until it answers
      ++stats.agent(i).deadline_missed;
      events.push_back({{"event", "deadline_missed"}, {"agent", i}, {"step", step_},
                        {"timeout_s", step_timeout_s_}});
      spdlog::warn("world: agent {} did not answer step {} within {} s", i, step_,
                   step_timeout_s_);
    } else {
      ++stats.agent(i).missing;
    }
  }
  stats.exchange(started_, published_, answered_);
  return events;
}

}  // namespace sextant::world
