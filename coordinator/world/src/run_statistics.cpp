#include "sextant/world/run_statistics.h"

#include <cmath>

namespace sextant::world {

namespace {

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

double per_item_us(double total_s, double count) { return count > 0 ? 1e6 * total_s / count : 0.0; }

double fraction(double part, double whole) { return whole > 0 ? part / whole : 0.0; }

}  // namespace

const char* rejection_name(Rejection cause) {
  switch (cause) {
    case Rejection::kMalformed:
      return "malformed";
    case Rejection::kUnknownAgent:
      return "unknown_agent";
    case Rejection::kForeignRun:
      return "foreign_run";
    case Rejection::kForeignSender:
      return "foreign_sender";
  }
  return "?";
}

std::uint64_t RunStatistics::reject(Rejection cause) {
  ++rejections_[cause];
  return ++rejected_;
}

void RunStatistics::command_received(int agent, double compute_time_s) {
  ++agents_[agent].commands;
  if (std::isfinite(compute_time_s) && compute_time_s >= 0.0) agent_compute_s_ += compute_time_s;
}

void RunStatistics::exchange(Clock::time_point started, Clock::time_point published,
                             Clock::time_point answered) {
  exchange_s_ += seconds(answered - started);
  exchange_times_s_.add(seconds(answered - started));
  publish_s_ += seconds(published - started);
  ++exchanges_;
}

std::vector<nlohmann::json> RunStatistics::close_window(long steps) {
  std::vector<nlohmann::json> events;
  for (size_t i = 0; i < agents_.size(); ++i) {
    AgentCounts& c = agents_[i];
    if (c.window_late + c.window_stale > 0) {
      events.push_back({{"event", "commands_late"}, {"agent", static_cast<int>(i)},
                        {"late", c.window_late}, {"stale", c.window_stale}, {"steps", steps}});
    }
    c.window_late = c.window_stale = 0;
  }
  return events;
}

nlohmann::json RunStatistics::command_totals(const Roster& roster) const {
  nlohmann::json per_agent = nlohmann::json::array();
  for (size_t i = 0; i < agents_.size(); ++i) {
    const AgentCounts& c = agents_[i];
    per_agent.push_back({{"agent", static_cast<int>(i)}, {"commands", c.commands},
                         {"late", c.late}, {"stale", c.stale}, {"missing", c.missing},
                         {"deadline_missed", c.deadline_missed},
                         {"rejected_by_agent", roster.rejected_by_agent(static_cast<int>(i))}});
  }
  return {{"event", "command_totals"}, {"agents", per_agent}, {"rejected", rejected_}};
}

nlohmann::json RunStatistics::summary_fields(long steps) const {
  AgentCounts total;
  for (const AgentCounts& c : agents_) {
    total.commands += c.commands;
    total.late += c.late;
    total.stale += c.stale;
    total.missing += c.missing;
    total.deadline_missed += c.deadline_missed;
  }
  nlohmann::json causes = nlohmann::json::object();
  for (const auto& [cause, count] : rejections_) causes[rejection_name(cause)] = count;
  return {
      {"rejections", causes},
      {"startup_s", startup_s},
      {"wall_s", wall_s},
      {"step_wall_us", per_item_us(wall_s, static_cast<double>(steps))},
      {"exchange_us", per_item_us(exchange_s_, static_cast<double>(exchanges_))},
      // Median and 90th percentile of the exchanges: the steady step, without the slower first
      // rounds that weigh in the means of a short run.
      {"exchange_p50_us", 1e6 * exchange_times_s_.quantile(0.5)},
      {"exchange_p90_us", 1e6 * exchange_times_s_.quantile(0.9)},
      {"publish_us", per_item_us(publish_s_, static_cast<double>(exchanges_))},
      {"late_commands", total.late},
      {"stale_commands", total.stale},
      {"missing_commands", total.missing},
      // Of the agents' commands due over the run (one per agent and step), the share not
      // applied fresh: held from an earlier step, too old, or none (realtime; issue 9's 1 %).
      {"late_or_missing_fraction",
       fraction(static_cast<double>(total.late + total.stale + total.missing),
                static_cast<double>(agents_.size()) * static_cast<double>(steps))},
      {"deadlines_missed", total.deadline_missed},
      {"rejected_samples", rejected_},
      {"sensing_resent", resent},
      {"agent_compute_us", per_item_us(agent_compute_s_, static_cast<double>(total.commands))},
  };
}

}  // namespace sextant::world
