#include <string>
#include <vector>

#include "sextant/record/channels.h"

namespace sextant::record {

const char* agent_life_name(AgentLife life) {
  switch (life) {
    case AgentLife::kStarting:
      return "starting";
    case AgentLife::kReady:
      return "ready";
    case AgentLife::kLost:
      return "lost";
    case AgentLife::kBack:
      return "back";
    case AgentLife::kFrozen:
      return "frozen";
  }
  return "?";
}

bool AgentStatus::operator==(const AgentStatus& other) const {
  return agent == other.agent && life == other.life && reason == other.reason &&
         late == other.late && stale == other.stale && missing == other.missing;
}

StatusTracker::StatusTracker(int agents)
    : statuses_(static_cast<std::size_t>(agents)),
      before_freeze_(static_cast<std::size_t>(agents), AgentLife::kReady) {
  for (int i = 0; i < agents; ++i) {
    statuses_[i].agent = i;
    statuses_[i].reason = "start";
  }
}

std::vector<AgentStatus> StatusTracker::start() {
  if (started_) return {};
  started_ = true;
  return statuses_;
}

std::vector<AgentStatus> StatusTracker::event(const nlohmann::json& line) {
  std::vector<AgentStatus> changed = changes(line);
  if (!started_) return {};  // the start's statuses include them
  return changed;
}

std::vector<AgentStatus> StatusTracker::changes(const nlohmann::json& line) {
  std::vector<AgentStatus> changed;
  if (!line.is_object()) return changed;
  const std::string kind = line.value("event", "");
  const int n = static_cast<int>(statuses_.size());
  auto agent_of = [&](const nlohmann::json& object) {
    const auto it = object.find("agent");
    if (it == object.end() || !it->is_number_integer()) return -1;
    const int agent = it->get<int>();
    return agent >= 0 && agent < n ? agent : -1;
  };
  auto update = [&](int agent, const AgentStatus& next) {
    if (next == statuses_[agent]) return;
    statuses_[agent] = next;
    changed.push_back(next);
  };
  auto count = [](const nlohmann::json& object, const char* key) -> std::uint64_t {
    const auto it = object.find(key);
    return it != object.end() && it->is_number_unsigned() ? it->get<std::uint64_t>() : 0;
  };
  auto live = [](const AgentStatus& s) {
    return s.life == AgentLife::kReady || s.life == AgentLife::kBack;
  };

  if (kind == "start_timeout") {
    // "missing": the agents not ready when the world gave up, "1, 3".
    const std::string missing = line.value("missing", "");
    std::size_t at = 0;
    while (at < missing.size()) {
      const std::size_t comma = missing.find(',', at);
      const std::string item = missing.substr(at, comma == std::string::npos ? comma : comma - at);
      try {
        const int agent = std::stoi(item);
        if (agent >= 0 && agent < n) {
          AgentStatus next = statuses_[agent];
          next.life = AgentLife::kStarting;
          next.reason = "start_timeout";
          update(agent, next);
        }
      } catch (const std::exception&) {
        // not a number: nothing to say of it
      }
      if (comma == std::string::npos) break;
      at = comma + 1;
    }
    return changed;
  }
  if (kind == "command_totals") {
    const auto agents = line.find("agents");
    if (agents == line.end() || !agents->is_array()) return changed;
    for (const nlohmann::json& entry : *agents) {
      const int agent = agent_of(entry);
      if (agent < 0) continue;
      AgentStatus next = statuses_[agent];
      next.late = count(entry, "late");
      next.stale = count(entry, "stale");
      next.missing = count(entry, "missing") + count(entry, "deadline_missed");
      if (!(next == statuses_[agent])) next.reason = "command_totals";
      update(agent, next);
    }
    return changed;
  }
  const int agent = agent_of(line);
  if (agent < 0) return changed;
  AgentStatus next = statuses_[agent];
  const std::string fault = line.value("kind", "");
  if (kind == "agent_killed") {
    next.life = AgentLife::kLost;
    next.reason = "killed";
  } else if (kind == "agent_restarted") {
    next.life = AgentLife::kBack;
    next.reason = "restarted";
  } else if (kind == "agent_lost") {
    if (!live(next) && next.life != AgentLife::kFrozen) return changed;  // lost already
    next.life = AgentLife::kLost;
    next.reason = line.value("reason", "lost");
  } else if (kind == "agent_back") {
    if (live(next)) return changed;
    next.life = AgentLife::kBack;
    next.reason = line.value("reason", "back");
  } else if (kind == "fault_start" && fault == "freeze") {
    before_freeze_[agent] = next.life;
    next.life = AgentLife::kFrozen;
    next.reason = "freeze";
  } else if (kind == "fault_end" && fault == "freeze") {
    if (next.life != AgentLife::kFrozen) return changed;
    next.life = before_freeze_[agent];
    next.reason = "unfrozen";
  } else if (kind == "deadline_missed") {
    ++next.missing;
    next.reason = "deadline_missed";
  } else if (kind == "commands_late") {
    next.late += count(line, "late");
    next.stale += count(line, "stale");
    next.reason = "commands_late";
  } else {
    return changed;
  }
  update(agent, next);
  return changed;
}

}  // namespace sextant::record
