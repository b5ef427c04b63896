#include "sextant/record/channels.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "json_text.h"

using namespace std::string_view_literals;
#include "schemas.h"
#include "sextant/geometry/geometry.h"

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

// ---------------------------------------------------------------------------------------------
// Status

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

// ---------------------------------------------------------------------------------------------
// Encoders

namespace {

constexpr std::string_view kIdentityOrientation = "{\"x\":0,\"y\":0,\"z\":0,\"w\":1}";

/// Each agent's pose of a row as JSON text, formatted once for every message that shows it:
/// {"position":{"x":..,"y":..,"z":..},"orientation":{"x":..,"y":..,"z":..,"w":..}}.
struct PoseTexts {
  std::string text;
  std::vector<std::size_t> pose_begin, position_end, pose_end;  // the position starts at
                                                                // pose_begin + 12
  std::string_view pose(int i) const {
    return std::string_view(text).substr(pose_begin[i], pose_end[i] - pose_begin[i]);
  }
  std::string_view position(int i) const {
    const std::size_t begin = pose_begin[i] + 12;  // past {"position":
    return std::string_view(text).substr(begin, position_end[i] - begin);
  }
};

void point(std::string& out, double x, double y, double z) {
  out += "{\"x\":"sv;
  json::number(out, x);
  out += ",\"y\":"sv;
  json::number(out, y);
  out += ",\"z\":"sv;
  json::number(out, z);
  out += '}';
}

void make_pose_texts(const Row& row, PoseTexts& poses) {
  const int n = static_cast<int>(row.p_W.cols());
  poses.text.clear();
  poses.pose_begin.resize(n);
  poses.position_end.resize(n);
  poses.pose_end.resize(n);
  for (int i = 0; i < n; ++i) {
    poses.pose_begin[i] = poses.text.size();
    poses.text += "{\"position\":"sv;
    point(poses.text, row.p_W(0, i), row.p_W(1, i), row.p_W(2, i));
    poses.position_end[i] = poses.text.size();
    // Foxglove's quaternion is (x, y, z, w); the CSV's (qw, qx, qy, qz).
    poses.text += ",\"orientation\":{\"x\":"sv;
    json::number(poses.text, row.q_W_B(1, i));
    poses.text += ",\"y\":"sv;
    json::number(poses.text, row.q_W_B(2, i));
    poses.text += ",\"z\":"sv;
    json::number(poses.text, row.q_W_B(3, i));
    poses.text += ",\"w\":"sv;
    json::number(poses.text, row.q_W_B(0, i));
    poses.text += "}}"sv;
    poses.pose_end[i] = poses.text.size();
  }
}

void color(std::string& out, std::string_view rgba) {
  out += "{\"r\":"sv;
  out += rgba;
  out += '}';
}

// Colours as the rest of "r":..,"g":..,"b":..,"a":..
constexpr std::string_view kAgentColor = "0.12,\"g\":0.47,\"b\":0.71,\"a\":1";
constexpr std::string_view kLabelColor = "1,\"g\":1,\"b\":1,\"a\":1";  // white
constexpr std::string_view kEdgeColor = "0.6,\"g\":0.6,\"b\":0.6,\"a\":1";
constexpr std::string_view kTargetColor = "1,\"g\":0.6,\"b\":0,\"a\":0.35";
constexpr std::string_view kAxisColors[3] = {"1,\"g\":0,\"b\":0,\"a\":1", "0,\"g\":1,\"b\":0,\"a\":1",
                                        "0,\"g\":0,\"b\":1,\"a\":1"};

/// x rounded to two significant digits (the sizes of the scene: the same digits row after row).
double two_digits(double x) {
  if (!(x > 0.0) || !std::isfinite(x)) return 0.1;
  const double unit = std::pow(10.0, std::floor(std::log10(x)) - 1.0);
  return std::round(x / unit) * unit;
}

/// The smallest edge length of the normalised target (1 without edges).
double shortest_target_edge(const RunInfo& run) {
  double shortest = std::numeric_limits<double>::infinity();
  for (const auto& [tail, head] : run.edges) {
    if (tail < 0 || head < 0 || tail >= run.target.cols() || head >= run.target.cols()) continue;
    shortest = std::min(shortest, (run.target.col(head) - run.target.col(tail)).norm());
  }
  return std::isfinite(shortest) && shortest > 0.0 ? shortest : 1.0;
}

void entity_start(std::string& out, const std::string& time, const char* id) {
  out += "{\"timestamp\":"sv;
  out += time;
  out += ",\"frame_id\":\"world\",\"id\":\""sv;
  out += id;
  out += "\",\"lifetime\":{\"sec\":0,\"nsec\":0},\"frame_locked\":false,\"metadata\":[],"
         "\"arrows\":[],\"cubes\":[],\"spheres\":[";
}

void identity_pose(std::string& out) {
  out += "{\"position\":{\"x\":0,\"y\":0,\"z\":0},\"orientation\":"sv;
  out += kIdentityOrientation;
  out += '}';
}

/// A LINE_LIST in pose `pose` (JSON text; empty: the identity, the world frame) over `points`
/// (JSON text of the points, comma separated) drawing the run's edges by index.
void edge_lines(std::string& out, const RunInfo& run, std::string_view pose,
                std::string_view points, const std::string& thickness, std::string_view rgba) {
  out += "{\"type\":2,\"pose\":"sv;
  if (pose.empty()) {
    identity_pose(out);
  } else {
    out += pose;
  }
  out += ",\"thickness\":"sv;
  out += thickness;
  out += ",\"scale_invariant\":false,\"points\":["sv;
  out += points;
  out += "],\"color\":"sv;
  color(out, rgba);
  out += ",\"colors\":[],\"indices\":["sv;
  bool first = true;
  for (const auto& [tail, head] : run.edges) {
    if (!first) out += ',';
    first = false;
    json::integer(out, tail);
    out += ',';
    json::integer(out, head);
  }
  out += "]}"sv;
}

/// x rounded to m decimals, given 10^m (k / 10^m, the double nearest the decimal k 10^-m,
/// whose shortest text is short).
double rounded(double x, double p10) { return std::round(x * p10) / p10; }

/// 10^m for m decimals, m within [0, 22] (where 10^m is exact).
double power_of_ten(double m) { return std::pow(10.0, std::clamp(m, 0.0, 22.0)); }

void entity_end(std::string& out) { out += ",\"triangles\":[],\"texts\":["sv; }

/// The ghost's points of the last row (its scale to three digits): the same text while the
/// scale stays within them.
struct GhostPoints {
  double scale = std::numeric_limits<double>::quiet_NaN();
  double p10 = 0.0;
  std::string text;
};

void formation_message(const RunInfo& run, const Row& row, const PoseTexts& poses,
                       std::string& out, GhostPoints& ghost) {
  const int n = static_cast<int>(row.p_W.cols());
  std::string time;
  json::time(time, log_time_ns(row.t));
  // Sizes from the formation's current scale and its target's shortest edge.
  const double diameter = two_digits(0.25 * shortest_target_edge(run) * row.scale);
  std::string size, axis, thickness;
  json::number(size, diameter);
  json::number(axis, 2.0 * diameter);
  json::number(thickness, two_digits(0.12 * diameter));
  const bool axes = run.law == "frameless";
  // What follows an agent's pose in its axes: the same for every agent.
  // The axes' points: the origin and the tips of e_x, e_y (and e_z in 3-D), each line from
  // the origin (white, inside the sphere) to its tip (red, green, blue).
  std::string axes_tail = ",\"thickness\":";
  axes_tail += thickness;
  axes_tail += ",\"scale_invariant\":false,\"points\":[{\"x\":0,\"y\":0,\"z\":0}"sv;
  const int count = run.dimension == 2 ? 2 : 3;
  for (int k = 0; k < count; ++k) {
    axes_tail += ",{\"x\":"sv;
    axes_tail += k == 0 ? axis : "0";
    axes_tail += ",\"y\":"sv;
    axes_tail += k == 1 ? axis : "0";
    axes_tail += ",\"z\":"sv;
    axes_tail += k == 2 ? axis : "0";
    axes_tail += '}';
  }
  axes_tail += "],\"color\":"sv;
  color(axes_tail, kLabelColor);
  axes_tail += ",\"colors\":["sv;
  color(axes_tail, kLabelColor);
  for (int k = 0; k < count; ++k) {
    axes_tail += ',';
    color(axes_tail, kAxisColors[k]);
  }
  axes_tail += count == 2 ? "],\"indices\":[0,1,0,2]}"sv : "],\"indices\":[0,1,0,2,0,3]}"sv;

  out.clear();
  out += "{\"deletions\":[],\"entities\":["sv;
  // Entity "agents": a sphere and a label each; under law (19) the body axes too.
  entity_start(out, time, "agents");
  for (int i = 0; i < n; ++i) {
    if (i) out += ',';
    // A sphere needs no attitude: its position alone (the body axes below carry the attitude).
    out += "{\"pose\":{\"position\":"sv;
    out += poses.position(i);
    out += ",\"orientation\":"sv;
    out += kIdentityOrientation;
    out += "},\"size\":{\"x\":"sv;
    out += size;
    out += ",\"y\":"sv;
    out += size;
    out += ",\"z\":"sv;
    out += size;
    out += "},\"color\":"sv;
    color(out, kAgentColor);
    out += '}';
  }
  out += "],\"cylinders\":[],\"lines\":["sv;
  if (axes) {
    for (int i = 0; i < n; ++i) {
      if (i) out += ',';
      // The body axes e_x, e_y, e_z of B_i: a LINE_LIST in the agent's own pose.
      out += "{\"type\":2,\"pose\":"sv;
      out += poses.pose(i);
      out += axes_tail;
    }
  }
  out += ']';
  entity_end(out);
  out += "],\"models\":[]},"sv;

  // Entity "edges": the sensing graph, one LINE_LIST indexing the agents' positions.
  std::string points;
  for (int i = 0; i < n; ++i) {
    if (i) points += ',';
    points += poses.position(i);
  }
  entity_start(out, time, "edges");
  out += "],\"cylinders\":[],\"lines\":["sv;
  edge_lines(out, run, "", points, thickness, kEdgeColor);
  out += ']';
  entity_end(out);
  out += "],\"models\":[]},"sv;

  // Entity "target": the target formation p* (normalised) at the current centroid and scale,
  // turned by the agents' mean attitude under law (19), whose bearings are in the body frames
  // (the formation converges to p* up to the common attitude the agents synchronise to). The
  // centroid and the attitude are the primitive's pose; its points are p* times the scale
  // rounded to three digits (the scale moves by O(dt) a step, Zhao & Zelazo Thm 13): a picture,
  // whose points stay the same text from row to row while the scale does not visibly change.
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (axes && n > 0) {
    Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
    for (int i = 0; i < n; ++i) {
      sum += rotation_from_quaternion(Eigen::Vector4d(row.q_W_B.col(i)));
    }
    R = nearest_rotation(sum);  // the chordal mean
  }
  const Eigen::Vector4d q = quaternion_from_rotation(R);
  std::string pose = "{\"position\":";
  point(pose, row.centroid_W.x(), row.centroid_W.y(), row.centroid_W.z());
  pose += ",\"orientation\":{\"x\":"sv;
  json::number(pose, q(1));
  pose += ",\"y\":"sv;
  json::number(pose, q(2));
  pose += ",\"z\":"sv;
  json::number(pose, q(3));
  pose += ",\"w\":"sv;
  json::number(pose, q(0));
  pose += "}}"sv;
  const double magnitude =
      row.scale > 0.0 && std::isfinite(row.scale) ? std::floor(std::log10(row.scale)) : 0.0;
  const double scale = rounded(row.scale, power_of_ten(2.0 - magnitude));  // three digits
  const double p10 = power_of_ten(6.0 - magnitude);
  if (!(scale == ghost.scale && p10 == ghost.p10)) {
    ghost.scale = scale;
    ghost.p10 = p10;
    ghost.text.clear();
    for (int i = 0; i < n && i < run.target.cols(); ++i) {
      if (i) ghost.text += ',';
      const Eigen::Vector3d p = scale * run.target.col(i);
      point(ghost.text, rounded(p.x(), p10), rounded(p.y(), p10), rounded(p.z(), p10));
    }
  }
  entity_start(out, time, "target");
  out += "],\"cylinders\":[],\"lines\":["sv;
  edge_lines(out, run, pose, ghost.text, thickness, kTargetColor);
  out += ']';
  entity_end(out);
  out += "],\"models\":[]}]}"sv;
}

void agents_message(const Row& row, const PoseTexts& poses, std::string& out) {
  out.clear();
  out += "{\"timestamp\":"sv;
  json::time(out, log_time_ns(row.t));
  out += ",\"frame_id\":\"world\",\"poses\":["sv;
  for (int i = 0; i < static_cast<int>(poses.pose_begin.size()); ++i) {
    if (i) out += ',';
    out += poses.pose(i);
  }
  out += "]}"sv;
}

}  // namespace

void encode_agents(const Row& row, std::string& out) {
  PoseTexts poses;
  make_pose_texts(row, poses);
  agents_message(row, poses, out);
}

void encode_formation(const RunInfo& run, const Row& row, std::string& out) {
  PoseTexts poses;
  make_pose_texts(row, poses);
  GhostPoints ghost;
  formation_message(run, row, poses, out, ghost);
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

ChannelId RunChannels::channel(const std::string& topic) const {
  const auto it = ids_.find(topic);
  if (it == ids_.end()) throw std::invalid_argument("no channel " + topic + " in this run");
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
  if (!run_.dds) throw std::logic_error("RunChannels::sensing: the run has no /dds channels");
  const std::uint64_t log = log_time_ns(t);
  sink_.write(sensing_, log, publish_time_ns ? publish_time_ns : log, cdr);
}

void RunChannels::command(double t, std::string_view cdr, std::uint64_t publish_time_ns) {
  if (!run_.dds) throw std::logic_error("RunChannels::command: the run has no /dds channels");
  const std::uint64_t log = log_time_ns(t);
  sink_.write(command_, log, publish_time_ns ? publish_time_ns : log, cdr);
}

void RunChannels::metadata(const std::string& name,
                           const std::map<std::string, std::string>& entries) {
  sink_.metadata(name, entries);
}

}  // namespace sextant::record
