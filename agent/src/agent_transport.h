#pragma once
// What an agent says and hears, without the middleware: the agent's side of the seam the world
// has (sextant/world/transport.h). AgentLogic talks to an AgentTransport and is told of
// samples by the transport calling its on_* functions; DdsAgentTransport (dds_agent_transport.h)
// is the real one, and tests/unit/agent drives AgentLogic through a transport in memory.

#include <array>
#include <cstdint>
#include <string>

#include "sextant/base/sender.h"
#include "sextant/model/world.h"

namespace sextant::agent {

// A participant as the transport identifies it: sextant::ParticipantId (sextant/base/sender.h,
// the GUID prefix of each of its writers). The world of a run is the participant that sent its
// spec.

enum class AgentState { kStarting, kReady, kStopping };

/// One AgentStatus sample (docs/extending.md, "The contract of an agent program").
struct StatusReport {
  int agent = 0;
  std::uint64_t run = 0;
  AgentState state = AgentState::kStarting;
  long last_step = -1;
  std::uint64_t commands = 0;
  std::uint64_t rejected = 0;
  long pid = 0;
  std::string message;
  std::string scheduling;
};

/// A formation spec sample, its content already validated by the transport (the agent's id, the
/// dimension, the law, the gains, the targets); whose it is and which run it names the logic
/// decides.
struct SpecReceived {
  AgentSpec spec;
  int agents = 0;
  std::uint64_t run = 0;
  Mode mode = Mode::kLockstep;
  bool finished = false;  // the world's run is over (the world's last word before it leaves)
};

/// A sensing sample as it arrived, not yet validated. Only the logic knows the spec and the
/// run it serves, so it decodes the sample: `decode` validates it against them (agent, run,
/// dimension, sizes, finite numbers, the spec's neighbours, the compass exactly under the
/// global law) into `round`, reusing its storage (the round before: no allocation per sample),
/// and throws InputError naming the field otherwise.
class ReceivedSensing {
 public:
  virtual void decode(const AgentSpec& spec, std::uint64_t run, SensingRound& round) const = 0;

 protected:
  virtual ~ReceivedSensing() = default;
};

/// What the agent says. The logic calls it from its main loop (status, liveliness, the control
/// endpoints) and from the thread that delivered a sensing sample (write_command).
class AgentTransport {
 public:
  virtual ~AgentTransport() = default;
  virtual void publish_status(const StatusReport& status) = 0;
  /// The agent's liveliness (its status writer's lease, docs/reliability.md).
  virtual void assert_liveliness() = 0;
  /// Creates the command writer and the sensing reader with the QoS of `mode` (the same in both
  /// modes, sextant/dds/qos.h): AgentLogic opens them at its start, before any spec, and keeps
  /// them for its first run. No sensing sample arrives before, and none after close_control()
  /// returned.
  virtual void open_control(Mode mode) = 0;
  virtual void close_control() = 0;
  /// Both directions to the world matched: the sensing reader and the command writer.
  virtual bool control_matched() const = 0;
  /// Writes agent i's answer to one round; false if the write failed.
  virtual bool write_command(std::uint64_t run, long step, int stage, const Twist& twist,
                             double compute_time_s) = 0;
};

}  // namespace sextant::agent
