#pragma once
// What the world process says and hears, without the middleware: WorldNode talks to a
// WorldTransport and is told of samples through WorldEvents. DdsWorldTransport
// (dds_transport.h) is the real one; tests drive WorldNode through a transport in memory.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sextant/model/world.h"

namespace sextant::world {

/// The writer of a sample as the transport identifies it (DDS: the writer's GUID, whose first
/// kParticipantBytes are its participant's GUID prefix). An agent's process owns its status
/// writer, so a restarted agent has a new one.
using WriterId = std::array<std::uint8_t, 16>;
constexpr size_t kParticipantBytes = 12;

/// Whether two writers belong to one participant (the same GUID prefix).
inline bool same_participant(const WriterId& a, const WriterId& b) {
  for (size_t k = 0; k < kParticipantBytes; ++k) {
    if (a[k] != b[k]) return false;
  }
  return true;
}

/// An agent's answer to one round, with its shape already checked against the run's dimension.
struct CommandSample {
  int agent = -1;
  std::uint64_t run = 0;
  long step = -1;
  int stage = 0;
  Twist twist;
  double compute_time_s = 0.0;
  WriterId writer{};  // who wrote it
  /// The sample serialised (CDR with its encapsulation header) when the SampleTap wants its
  /// step; empty otherwise.
  std::string cdr;
};

/// Hears the samples of the exchange as they go over the wire, serialised, for run.mcap's
/// /dds/sensing and /dds/command (docs/recording.md). The transport calls it on its own
/// threads: it must be thread-safe.
class SampleTap {
 public:
  virtual ~SampleTap() = default;
  /// Whether the samples of the rounds of `step` are wanted (only those are serialised).
  virtual bool wants(long step) const = 0;
  /// A sensing sample the transport wrote (also when written again), of `step` at time t.
  virtual void sensing(long step, double t, std::string cdr) = 0;
};

enum class AgentState { kStarting, kReady, kStopping };

struct StatusSample {
  int agent = -1;
  std::uint64_t run = 0;
  AgentState state = AgentState::kStarting;
  long pid = 0;
  std::string scheduling;
  std::uint64_t rejected = 0;  // samples the agent rejected so far
};

/// What the world hears. The transport calls these on its own threads, one sample at a time
/// per topic; a sample it could not even read (wrong sizes, NaN) arrives as on_rejected.
class WorldEvents {
 public:
  virtual ~WorldEvents() = default;
  virtual void on_command(CommandSample&& sample) = 0;
  virtual void on_status(const StatusSample& sample, const WriterId& writer) = 0;
  /// The liveliness of a status writer changed: `lost` (its lease expired or it left while
  /// alive) or `back` (alive again).
  virtual void on_liveliness(const WriterId& writer, bool lost, bool back) = 0;
  virtual void on_rejected(const std::string& what) = 0;
};

/// What the world says.
class WorldTransport {
 public:
  virtual ~WorldTransport() = default;
  /// Publishes every agent's formation spec (durable: a restarted agent gets it again).
  virtual void publish_specs(const std::vector<AgentSpec>& specs, std::uint64_t run,
                             Mode mode) = 0;
  /// Fills agent i's sensing sample of a round (kept until the next prepare, for resends);
  /// `compass` is empty unless the law is the global one.
  virtual void prepare_sensing(int agent, long step, int stage, double t,
                               const std::vector<NeighbourMeasurement>& measurements,
                               const Eigen::MatrixXd& compass) = 0;
  /// Writes agent i's prepared sample (again, for a resend); false if the write failed.
  virtual bool send_sensing(int agent) = 0;
  virtual void publish_telemetry(const WorldState& state, long step, long steps, double t,
                                 double bearing_error, double sync_error, bool finished) = 0;
  /// Whether agent i's sensing reader is matched (its samples can arrive).
  virtual bool sensing_matched(int agent) const = 0;
  /// Command writers matched to the world's reader.
  virtual int command_writers() const = 0;
  /// The transport's domain (for summary.json).
  virtual int domain() const = 0;
  /// From now on, tell `tap` of every sensing sample written and serialise the commands read
  /// into CommandSample::cdr, for the steps it wants (null: stop). A transport without a wire
  /// (the tests' in memory) may ignore it.
  virtual void set_sample_tap(SampleTap* tap) { (void)tap; }
};

}  // namespace sextant::world
