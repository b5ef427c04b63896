#include "sextant/record/channels.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "json_text.h"
#include "scene.h"
#include "schemas.h"
#include "sextant/base/error.h"

using namespace std::string_view_literals;

namespace sextant::record {

std::uint64_t log_time_ns(double t) {
  if (!(t > 0.0)) return 0;  // also NaN
  const double ns = std::round(t * 1e9);
  if (ns >= 1.8e19) return std::numeric_limits<std::uint64_t>::max();
  return static_cast<std::uint64_t>(ns);
}

std::uint64_t wall_clock_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}


void encode_errors(const Row& row, std::string& out) {
  out.clear();
  out += "{\"timestamp\":"sv;
  json::time(out, log_time_ns(row.t));
  out += ",\"t\":"sv;
  json::number(out, row.t);
  out += ",\"step\":"sv;
  json::integer(out, row.step);
  out += ",\"bearing_error\":"sv;
  json::number(out, row.bearing_error);
  out += ",\"sync_error\":"sv;
  json::number(out, row.sync_error);
  out += ",\"centroid_drift\":"sv;
  json::number(out, row.centroid_drift);
  out += ",\"scale_drift\":"sv;
  json::number(out, row.scale_drift);
  out += ",\"min_distance\":"sv;
  json::number(out, row.min_distance);
  out += '}';
}

int log_level(const nlohmann::json& line) {
  const std::string kind = line.is_object() ? line.value("event", "") : "";
  for (const char* error : {"diverged", "start_timeout", "agent_lost"}) {
    if (kind == error) return 4;
  }
  for (const char* warning : {"agent_killed", "fault_start", "deadline_missed", "commands_late",
                              "overruns", "interrupted"}) {
    if (kind == warning) return 3;
  }
  return 2;
}

void encode_log(const nlohmann::json& line, double t, std::string& out) {
  out.clear();
  out += "{\"timestamp\":"sv;
  json::time(out, log_time_ns(t));
  out += ",\"level\":"sv;
  json::integer(out, log_level(line));
  out += ",\"message\":"sv;
  json::string(out, line.dump());
  out += ",\"name\":"sv;
  json::string(out, line.is_object() ? line.value("event", "") : "");
  out += ",\"file\":\"\",\"line\":0}"sv;
}

void encode_status(const AgentStatus& status, double t, std::string& out) {
  out.clear();
  out += "{\"timestamp\":"sv;
  json::time(out, log_time_ns(t));
  out += ",\"t\":"sv;
  json::number(out, t);
  out += ",\"agent\":"sv;
  json::integer(out, status.agent);
  out += ",\"state\":\""sv;
  out += agent_life_name(status.life);
  out += "\",\"reason\":"sv;
  json::string(out, status.reason);
  out += ",\"late\":"sv;
  json::integer(out, status.late);
  out += ",\"stale\":"sv;
  json::integer(out, status.stale);
  out += ",\"missing\":"sv;
  json::integer(out, status.missing);
  out += '}';
}

// ---------------------------------------------------------------------------------------------
// Channels

std::vector<Channel> run_channels(const RunInfo& run) {
  auto json_channel = [](const char* topic, const char* schema, std::string data) {
    return Channel{topic, "json", Schema{schema, "jsonschema", std::move(data)}, {}};
  };
  std::vector<Channel> channels = {
      json_channel(kFormationTopic, "foxglove.SceneUpdate", scene_update_schema()),
      json_channel(kAgentsTopic, "foxglove.PosesInFrame", poses_in_frame_schema()),
      json_channel(kErrorsTopic, "sextant.Errors", errors_schema()),
      json_channel(kEventsTopic, "foxglove.Log", log_schema()),
      json_channel(kStatusTopic, "sextant.AgentStatus", agent_status_schema()),
  };
  if (run.dds) {
    // As eProsima's DDS Record & Replay records them: the IDL text, the serialised samples.
    channels.push_back(Channel{kSensingTopic, "cdr",
                               Schema{"sextant::msg::Sensing", "omgidl", idl_text("sensing")},
                               {{"dds_topics", "sextant/sensing/<agent>"}}});
    channels.push_back(Channel{kCommandTopic, "cdr",
                               Schema{"sextant::msg::Command", "omgidl", idl_text("command")},
                               {{"dds_topics", "sextant/command (or per agent)"}}});
  }
  return channels;
}

std::map<std::string, std::string> run_metadata(const RunInfo& run) {
  nlohmann::json edges = nlohmann::json::array();
  for (const auto& [tail, head] : run.edges) edges.push_back({tail, head});
  // The normalised target p*, one [x, y, z] per agent: what a viewer needs to tell each edge's
  // bearing error g*_ij = (p*_j - p*_i)/|p*_j - p*_i| (sextant view colours the edges by it).
  nlohmann::json target = nlohmann::json::array();
  for (int i = 0; i < run.target.cols(); ++i) {
    target.push_back({run.target(0, i), run.target(1, i), run.target(2, i)});
  }
  return {{"scenario", run.scenario},
          {"target", target.dump()},
          {"mode", run.mode},
          {"law", run.law},
          {"dimension", std::to_string(run.dimension)},
          {"agents", std::to_string(run.agents)},
          {"dt", nlohmann::json(run.dt).dump()},
          {"steps", std::to_string(run.steps)},
          {"record_every", std::to_string(run.record_every)},
          {"edges", edges.dump()}};
}

struct RunChannels::Cache {
  PoseTexts poses;
  GhostPoints ghost;
};

RunChannels::~RunChannels() = default;

RunChannels::RunChannels(ChannelSink& sink, RunInfo run)
    : sink_(sink), run_(std::move(run)), tracker_(run_.agents), cache_(std::make_unique<Cache>()) {
  for (const Channel& channel : run_channels(run_)) {
    ids_[channel.topic] = sink_.add_channel(channel);
  }
  formation_ = ids_.at(kFormationTopic);
  agents_ = ids_.at(kAgentsTopic);
  errors_ = ids_.at(kErrorsTopic);
  events_ = ids_.at(kEventsTopic);
  status_ = ids_.at(kStatusTopic);
  if (run_.dds) {
    sensing_ = ids_.at(kSensingTopic);
    command_ = ids_.at(kCommandTopic);
  }
  sink_.metadata("sextant.run", run_metadata(run_));
}

std::optional<ChannelId> RunChannels::channel(const std::string& topic) const {
  const auto it = ids_.find(topic);
  if (it == ids_.end()) return std::nullopt;
  return it->second;
}

void RunChannels::row(const Row& row, std::uint64_t publish_time_ns) {
  const std::uint64_t log = log_time_ns(row.t);
  const std::uint64_t publish = publish_time_ns ? publish_time_ns : log;
  PoseTexts& poses = cache_->poses;
  make_pose_texts(row, poses);
  agents_message(row, poses, buffer_);
  sink_.write(agents_, log, publish, buffer_);
  formation_message(run_, row, poses, buffer_, cache_->ghost);
  sink_.write(formation_, log, publish, buffer_);
  encode_errors(row, buffer_);
  sink_.write(errors_, log, publish, buffer_);
  status_changes(tracker_.start(), row.t, publish_time_ns);
}

void RunChannels::event(const nlohmann::json& line, double t, std::uint64_t publish_time_ns) {
  const std::uint64_t log = log_time_ns(t);
  encode_log(line, t, buffer_);
  sink_.write(events_, log, publish_time_ns ? publish_time_ns : log, buffer_);
  status_changes(tracker_.event(line), t, publish_time_ns);
}

void RunChannels::status_changes(const std::vector<AgentStatus>& changes, double t,
                                 std::uint64_t publish_time_ns) {
  const std::uint64_t log = log_time_ns(t);
  for (const AgentStatus& status : changes) {
    encode_status(status, t, buffer_);
    sink_.write(status_, log, publish_time_ns ? publish_time_ns : log, buffer_);
  }
}

void RunChannels::sensing(double t, std::string_view cdr, std::uint64_t publish_time_ns) {
  SEXTANT_DEMAND(run_.dds);  // the run has /dds channels
  const std::uint64_t log = log_time_ns(t);
  sink_.write(sensing_, log, publish_time_ns ? publish_time_ns : log, cdr);
}

void RunChannels::command(double t, std::string_view cdr, std::uint64_t publish_time_ns) {
  SEXTANT_DEMAND(run_.dds);
  const std::uint64_t log = log_time_ns(t);
  sink_.write(command_, log, publish_time_ns ? publish_time_ns : log, cdr);
}

void RunChannels::metadata(const std::string& name,
                           const std::map<std::string, std::string>& entries) {
  sink_.metadata(name, entries);
}

}  // namespace sextant::record
