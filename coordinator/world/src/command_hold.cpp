#include "sextant/world/command_hold.h"

namespace sextant::world {

CommandHold::CommandHold(double max_command_age_s)
    : max_age_(max_command_age_s), sent_(static_cast<size_t>(kSentHistory)) {}

void CommandHold::sensing_sent(long step, Clock::time_point t) { sent_at(step) = t; }

void CommandHold::gather(const LatestCommands& latest, long step, Clock::time_point now,
                         RunStatistics& stats, std::vector<Twist>& commands) const {
  // The tick's commands are copied into the storage of the tick before (no allocation per
  // agent and tick once every agent has answered); an agent without one gets the empty twist.
  commands.resize(static_cast<size_t>(latest.agents()));
  const auto none = [](Twist& twist) {
    twist.v.resize(0);
    twist.w.resize(0);
  };
  for (int i = 0; i < latest.agents(); ++i) {
    const HeldCommand& held = latest.of(i);
    AgentCounts& counts = stats.agent(i);
    if (!held.present || held.step < step - kSentHistory + 1 || held.step > step) {
      ++counts.missing;
      none(commands[i]);
      continue;
    }
    if (now - sent_at(held.step) > max_age_) {
      ++counts.stale;  // the zero-order hold ends: too old to apply
      ++counts.window_stale;
      none(commands[i]);
      continue;
    }
    if (held.step < step) {
      ++counts.late;  // held from an earlier step
      ++counts.window_late;
    }
    commands[i] = held.twist;
  }
}

}  // namespace sextant::world
