#pragma once
// The channels of a run (docs/recording.md): one contract for DIR/run.mcap and for the live
// view (`sextant view`, the Foxglove WebSocket protocol). Whatever records or streams a run
// goes through this layer, so that a file and a live stream carry the same bytes:
//
//   - a ChannelSink takes channels (topic, message encoding, schema) and timestamped messages:
//     McapWriter (mcap_writer.h) is one; a WebSocket server is another;
//   - the encoders turn what a run records (a row of the state, an events.jsonl line, an
//     agent's status change) into the message bytes of its channel;
//   - RunChannels adds the run's channels to a sink and writes each recorded thing on them
//     with those encoders (and tracks the agents' status from the events).
//
// The channels (message encoding json unless said):
//   /formation    foxglove.SceneUpdate   every agent (a sphere; its body axes under law (19)),
//                                        every sensing edge, the target formation as a
//                                        translucent ghost at the current centroid, scale and
//                                        (law (19)) mean attitude; one message per row
//   /agents       foxglove.PosesInFrame  every agent's position and attitude in frame "world"
//   /errors       sextant.Errors         bearing and sync error, centroid and scale drift,
//                                        minimum distance; one message per row
//   /events       foxglove.Log           every events.jsonl line, as written, with its level
//   /status       sextant.AgentStatus    an agent's life and late/missing counts when it changes
//   /dds/sensing  sextant::msg::Sensing  (run only) schema encoding omgidl (idl/sensing.idl),
//                                        message encoding cdr: each sample the world wrote
//   /dds/command  sextant::msg::Command  (run only) idl/command.idl, cdr: each answer accepted
//
// Times: a message's log time is the simulated time t in ns (log_time_ns); its publish time is
// the wall clock in `run` and the log time in `sim`. Numbers are printed shortest round-trip
// exact (std::to_chars), so each reads back to the double the CSV's 17 digits read back to.
//
// Thread safety: none here (a sink and RunChannels are used from one thread at a time;
// RecordingThread, recording_thread.h, moves the encoding off the caller's thread).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sextant::record {

using ChannelId = std::uint16_t;

/// A message schema as MCAP's Schema record and the Foxglove WebSocket advertisement carry it.
struct Schema {
  std::string name;      // "foxglove.SceneUpdate", "sextant.Errors", "sextant::msg::Sensing"
  std::string encoding;  // "jsonschema" or "omgidl"
  std::string data;      // the JSON Schema text, or the IDL text (self-contained)
};

struct Channel {
  std::string topic;             // "/formation"
  std::string message_encoding;  // "json" or "cdr"
  Schema schema;
  std::map<std::string, std::string> metadata;
};

/// Where channels and their messages go.
class ChannelSink {
 public:
  virtual ~ChannelSink() = default;
  /// Adds a channel (and its schema, shared by channels of the same schema) and returns the
  /// id to write it with.
  virtual ChannelId add_channel(const Channel& channel) = 0;
  /// One message: `data` in the channel's message encoding; times in ns (see above).
  virtual void write(ChannelId channel, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                     std::string_view data) = 0;
  /// Named key-value data about the whole run (MCAP's Metadata record): "sextant.run" at the
  /// start, "sextant.summary" (summary.json) at the end. A live sink may ignore it.
  virtual void metadata(const std::string& name,
                        const std::map<std::string, std::string>& entries) {
    (void)name;
    (void)entries;
  }
};

/// The topics, and the schema names of the JSON channels of our own.
inline constexpr const char* kFormationTopic = "/formation";
inline constexpr const char* kAgentsTopic = "/agents";
inline constexpr const char* kErrorsTopic = "/errors";
inline constexpr const char* kEventsTopic = "/events";
inline constexpr const char* kStatusTopic = "/status";
inline constexpr const char* kSensingTopic = "/dds/sensing";
inline constexpr const char* kCommandTopic = "/dds/command";
/// The frame every pose and scene entity is in (the world frame W).
inline constexpr const char* kWorldFrame = "world";

/// Log time of a simulated time t in seconds: round(t * 1e9) ns, 0 for t <= 0 or not finite.
std::uint64_t log_time_ns(double t);
/// The wall clock now, ns since the Unix epoch (publish times in `run`).
std::uint64_t wall_clock_ns();

/// What the channels need to know of a run once (its scenario and mode).
struct RunInfo {
  std::string scenario;        // the scenario's name
  std::string mode;            // "sim", "lockstep", "realtime"
  std::string law;             // "frameless" (19) or "global" (8)
  int dimension = 3;
  int agents = 0;
  double dt = 0.0;
  long steps = 0;
  int record_every = 1;
  std::vector<std::array<int, 2>> edges;  // the sensing graph, (tail, head) in file order
  /// The target formation p* normalised to centroid 0 and scale 1 (Zhao & Zelazo Sec. III-A),
  /// 3 x n (z = 0 in 2-D; the first three coordinates above 3-D): the ghost's shape.
  Eigen::Matrix3Xd target;
  bool dds = false;  // the run's DDS exchange too: /dds/sensing and /dds/command
};

/// The state at one recorded step: what trajectory.csv and errors.csv hold for it, the same
/// doubles, and the metrics of /errors.
struct Row {
  long step = 0;
  double t = 0.0;
  Eigen::Matrix3Xd p_W;    // positions, 3 x n: px, py, pz of trajectory.csv (pz = 0 in 2-D)
  Eigen::Matrix4Xd q_W_B;  // attitudes R_W_Bi as unit quaternions (w, x, y, z): qw..qz
  double bearing_error = 0.0;  // errors.csv (FormationErrors)
  double sync_error = 0.0;
  double centroid_drift = 0.0;  // |centroid(t) - centroid(0)|, as summary.json's
  double scale_drift = 0.0;     // |scale(t) - scale(0)|
  double min_distance = 0.0;    // the smallest distance between two agents at this step
  Eigen::Vector3d centroid_W = Eigen::Vector3d::Zero();  // centroid(t) (the ghost's place)
  double scale = 0.0;                                     // scale(t) (the ghost's size)
};

/// An agent's life as /status tells it.
enum class AgentLife { kStarting, kReady, kLost, kBack, kFrozen };
const char* agent_life_name(AgentLife life);

struct AgentStatus {
  int agent = 0;
  AgentLife life = AgentLife::kReady;
  std::string reason;  // why it changed: "killed", "restarted", "liveliness", "stopped", ...
  std::uint64_t late = 0;     // commands applied late (realtime: held from an earlier step)
  std::uint64_t stale = 0;    // commands too old to apply (realtime)
  std::uint64_t missing = 0;  // answers missing (lockstep: deadlines missed)
  bool operator==(const AgentStatus& other) const;
};

/// Every agent's status through a run, from its events.jsonl lines: the clock starts with every
/// agent ready (a run starts only once all are, or records who was still starting when it gave
/// up: start_timeout); agent_killed / agent_lost make it lost, agent_restarted / agent_back
/// back, a freeze fault frozen until it ends; deadline_missed, commands_late and command_totals
/// update its counts.
class StatusTracker {
 public:
  explicit StatusTracker(int agents);
  /// The statuses at the start of the clock (once; later calls return nothing).
  std::vector<AgentStatus> start();
  /// The statuses an events.jsonl line changes (none before start(): folded into it).
  std::vector<AgentStatus> event(const nlohmann::json& line);
  const std::vector<AgentStatus>& statuses() const { return statuses_; }

 private:
  std::vector<AgentStatus> changes(const nlohmann::json& line);
  std::vector<AgentStatus> statuses_;
  std::vector<AgentLife> before_freeze_;
  bool started_ = false;
};

// Encoders: each clears `out` and writes one message of its channel (JSON, no newline).

/// /agents: foxglove.PosesInFrame of the row in frame "world".
void encode_agents(const Row& row, std::string& out);
/// /formation: foxglove.SceneUpdate of the row (entities "agents", "edges", "target").
void encode_formation(const RunInfo& run, const Row& row, std::string& out);
/// /errors: sextant.Errors of the row.
void encode_errors(const Row& row, std::string& out);
/// /events: foxglove.Log of an events.jsonl line (message: the line exactly as events.jsonl
/// has it; name: its "event"; level by kind) at scenario time t.
void encode_log(const nlohmann::json& line, double t, std::string& out);
/// /status: sextant.AgentStatus at scenario time t.
void encode_status(const AgentStatus& status, double t, std::string& out);
/// The foxglove.Log level of an event (2 INFO, 3 WARNING, 4 ERROR).
int log_level(const nlohmann::json& line);

/// The run's channels, in the order RunChannels adds them (the /dds ones when run.dds).
std::vector<Channel> run_channels(const RunInfo& run);
/// The metadata "sextant.run": scenario, mode, law, dimension, agents, dt, steps,
/// record_every, edges (JSON), target (JSON: the normalised p*, [x, y, z] per agent).
std::map<std::string, std::string> run_metadata(const RunInfo& run);

/// The run's channels on a sink: adds them (and the "sextant.run" metadata) when made, then
/// writes what the run records. `publish_time_ns` 0: the log time (sim).
class RunChannels {
 public:
  RunChannels(ChannelSink& sink, RunInfo run);
  ~RunChannels();
  /// /formation, /agents, /errors of a recorded row; the first row also starts /status.
  void row(const Row& row, std::uint64_t publish_time_ns = 0);
  /// /events of an events.jsonl line at scenario time t (its "t" is the line's own), and the
  /// /status changes it makes.
  void event(const nlohmann::json& line, double t, std::uint64_t publish_time_ns = 0);
  /// /dds/sensing, /dds/command: one serialised sample (CDR with its encapsulation header).
  void sensing(double t, std::string_view cdr, std::uint64_t publish_time_ns = 0);
  void command(double t, std::string_view cdr, std::uint64_t publish_time_ns = 0);
  /// Metadata passed to the sink (e.g. "sextant.summary" at the end).
  void metadata(const std::string& name, const std::map<std::string, std::string>& entries);

  const RunInfo& run() const { return run_; }
  std::optional<ChannelId> channel(const std::string& topic) const;  // the id a topic got

 private:
  void status_changes(const std::vector<AgentStatus>& changes, double t, std::uint64_t publish);

  ChannelSink& sink_;
  RunInfo run_;
  std::map<std::string, ChannelId> ids_;
  ChannelId formation_ = 0, agents_ = 0, errors_ = 0, events_ = 0, status_ = 0;
  ChannelId sensing_ = 0, command_ = 0;
  StatusTracker tracker_;
  std::string buffer_;  // the message being encoded, reused
  struct Cache;         // what one row's messages share and the next row may reuse
  std::unique_ptr<Cache> cache_;
};

}  // namespace sextant::record
