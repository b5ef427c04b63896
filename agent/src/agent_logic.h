#pragma once
// One agent without its middleware: which spec and which world it serves, the validation of
// every sample, the controller's answer to each sensing round, its status and when it leaves
// (docs/extending.md, "The contract of an agent program"). It talks to an AgentTransport
// (agent_transport.h); AgentNode (agent_node.h) wires it to the DDS one, tests/unit/agent to
// one in memory. It never sees world-frame data; the compass R_W_B arrives only for law (8).

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "agent_transport.h"
#include "sextant/agent/controller.h"
#include "world_watch.h"

namespace sextant::agent {

struct AgentLogicOptions {
  int agent = 0;
  std::uint64_t run = 0;  // 0: follow the run of the first spec received
  /// The agent's law; empty: paper_controller (Zhao & Zelazo (19) or (8)).
  ControllerFactory controllers;
  /// Empty: every round is answered (agent_main.h ProgramOptions).
  SensingFilter sensing_filter;
  /// Leave when the world that fed this agent disappears (no orphans when the world dies).
  bool exit_with_world = true;
  /// A world cut off (its liveliness lapsed: a partition, or dead) is waited for this long before the
  /// agent gives up (exit 1); a world that said goodbye is left at once (WorldWatch).
  double world_lost_timeout_s = 30.0;
  /// The agent's liveliness is asserted this often (AgentNode: a quarter of its status
  /// writer's lease, 1 s by deploy/profiles/topics.xml).
  double liveliness_period_s = 0.25;
};

struct AgentCounters {
  std::uint64_t commands = 0;
  std::uint64_t rejected = 0;
  long last_step = -1;
};

/// Throws InputError unless `twist` has the shape the world accepts for `spec` (v of size d, w
/// empty or of the rotation generator's size) and is finite.
void require_twist_shape(const Twist& twist, const AgentSpec& spec);

class AgentLogic {
 public:
  /// Says AGENT_STARTING on `transport`, which must outlive the logic.
  AgentLogic(const AgentLogicOptions& options, AgentTransport& transport);

  /// Opens the control endpoints (command writer, sensing reader) at once, before any spec, so
  /// that they are discovered, and under DDS-Security their crypto tokens exchanged, together
  /// with the status writer and the spec reader in the agent's first discovery round instead
  /// of a second one after the spec (docs/security.md, "Start-up of a secure run"). Then
  /// serves until `stop` is set or the world left (0), or the controller failed or the world
  /// stayed cut off for world_lost_timeout_s (1). A factory's InputError (a spec the law
  /// refuses, or none made) propagates: the program exits 2.
  int run(const std::atomic<bool>& stop);
  /// Says AGENT_STOPPING and closes the control endpoints (after run, before the transport
  /// goes).
  void leave();
  AgentCounters counters() const;

  // What the transport hears, on its own threads, one sample at a time per topic.
  /// A spec for this agent (the transport drops the other agents' specs of a shared topic).
  void on_spec(const SpecReceived& spec, const ParticipantId& sender);
  void on_sensing(const ReceivedSensing& sample, const ParticipantId& sender);
  /// The world's sensing writers now matched to the agent's reader.
  void on_sensing_matched(int current);
  /// A participant was dropped (its lease expired: `dropped`) or left (said goodbye).
  void on_participant_gone(const ParticipantId& participant, bool dropped);
  /// The liveliness of a spec writer of `participant` lapsed (`alive` false) or came back: the
  /// world's own, since participants have no lease (docs/reliability.md).
  void on_spec_liveliness(const ParticipantId& participant, bool alive);
  /// A sample the transport could not read (its content is invalid): counted, logged.
  void on_rejected(const std::string& what);

 private:
  /// Writes the agent's status; returns the rejection count it carried.
  std::uint64_t publish_status(AgentState state, const std::string& message);
  void start_control();
  /// The transport's, with control_open_ (and the reader's matches) kept in step.
  void open_control(Mode mode);
  void close_control();

  const AgentLogicOptions options_;
  AgentTransport& transport_;
  const std::string scheduling_;  // app::process_scheduling(), reported in every status
  const long pid_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;  // the main loop (run) waits on it with mutex_
  std::optional<SpecReceived> pending_spec_;  // received, not yet in use
  ParticipantId pending_world_{};             // who sent it

  // The run served. Written by start_control (under mutex_) only while no sensing callback
  // reads it: for the first run before armed_ is set (on_sensing reads nothing before it sees
  // armed_), for a later run while the control endpoints are closed (AgentTransport::
  // open_control); read by on_sensing without a lock: the per-sample path takes no lock, as a
  // bare echo takes none.
  std::atomic<bool> armed_{false};          // a run is served: sensing samples are decoded
  std::optional<ParticipantId> world_;      // the world of the run served: the only
                                            // participant whose sensing and spec count
  std::unique_ptr<Controller> controller_;  // in use by the sensing callback
  AgentSpec spec_;                          // the spec it was made for
  std::uint64_t run_ = 0;

  // The sensing callback's own (one sample at a time): the round decoded and the answer,
  // reused from one sample to the next so that answering allocates nothing.
  SensingRound round_;
  Twist twist_;

  // Counters: written by the sensing callback, read by the status (relaxed atomics).
  std::atomic<std::uint64_t> commands_{0};
  std::atomic<long> last_step_{-1};
  std::uint64_t rejected_ = 0;  // under mutex_
  int sensing_matched_ = 0;     // under mutex_: the world's writers matched to the open reader

  std::string failure_;     // the controller failed (under mutex_): run() exits 1
  WorldWatch world_watch_;  // under mutex_: whether the world is still there to serve
                            // (told of matches only once a run is served)

  // The main loop's own (run, start_control, leave).
  bool control_open_ = false;
};

}  // namespace sextant::agent
