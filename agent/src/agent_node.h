#pragma once
// One agent as a DDS node: AgentLogic (agent_logic.h) over the DDS transport. The transport
// reads the agent's spec from the FormationSpec topic and its Sensing topic, writes its Command
// and AgentStatus (whose writer carries the agent's liveliness lease), and tells the logic when
// the world's participant goes. It never subscribes to anything with world-frame data. Internal
// to the agent library: an agent program sees only agent_main.h and controller.h.

#include <memory>

#include "agent_logic.h"
#include "sextant/dds/participant.h"

namespace sextant::agent {

struct AgentOptions : AgentLogicOptions {
  dds::ParticipantOptions participant;
};

/// AgentTransport over Fast DDS: the topics of docs/runtime.md with the QoS of
/// sextant/dds/qos.h, samples converted (and their content checked) by sextant/dds/convert.h.
class DdsAgentTransport : public AgentTransport {
 public:
  /// Creates the agent's participant (id dds::agent_participant_id) and its status writer.
  explicit DdsAgentTransport(const AgentOptions& options);
  ~DdsAgentTransport() override;

  /// From now on `logic` hears of specs and of participants leaving; it must outlive listening
  /// (stop_listening) and every control endpoint (close_control).
  void listen(AgentLogic& logic);
  void stop_listening();

  void publish_status(const StatusReport& status) override;
  void assert_liveliness() override;
  void open_control(Mode mode) override;
  void close_control() override;
  bool control_matched() const override;
  bool write_command(std::uint64_t run, long step, int stage, const Twist& twist,
                     double compute_time_s) override;

 private:
  struct Endpoints;
  std::unique_ptr<Endpoints> endpoints_;
};

class AgentNode {
 public:
  explicit AgentNode(const AgentOptions& options);
  ~AgentNode();

  /// AgentLogic::run.
  int run(const std::atomic<bool>& stop) { return logic_.run(stop); }
  AgentCounters counters() const { return logic_.counters(); }

 private:
  DdsAgentTransport transport_;  // first member: destroyed after the logic stopped using it
  AgentLogic logic_;
};

}  // namespace sextant::agent
