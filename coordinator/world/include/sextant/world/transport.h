#pragma once
// What the world process says and hears, without the middleware: WorldNode talks to a
// WorldTransport and is told of samples through WorldEvents. DdsWorldTransport
// (dds_transport.h) is the real one; tests drive WorldNode through a transport in memory.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sextant/base/sender.h"
#include "sextant/model/world.h"

namespace sextant::world {

// The writer of a sample as the transport identifies it: sextant::WriterId
// (sextant/base/sender.h). An agent's process owns its status writer, so a restarted agent has
// a new one.

/// An agent's answer to one round, with its shape already checked against the run's dimension.
struct CommandSample {
  int agent = -1;
  std::uint64_t run = 0;
  long step = -1;
  int stage = 0;
  Twist twist;
  double compute_time_s = 0.0;
  WriterId writer{};  // who wrote it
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
};

}  // namespace sextant::world
