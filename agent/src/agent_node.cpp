#include "agent_node.h"

#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <sextant/msg/commandPubSubTypes.h>
#include <sextant/msg/formation_specPubSubTypes.h>
#include <sextant/msg/sensingPubSubTypes.h>
#include <sextant/msg/statusPubSubTypes.h>

#include <mutex>

#include "sextant/base/error.h"
#include "sextant/dds/convert.h"
#include "sextant/dds/endpoints.h"
#include "sextant/dds/qos.h"
#include "sextant/dds/security.h"
#include "sextant/dds/sender.h"
#include "sextant/dds/topics.h"

namespace sextant::agent {

namespace {

using SpecReader = dds::TopicReader<msg::FormationSpec, msg::FormationSpecPubSubType>;
using SensingReader = dds::TopicReader<msg::Sensing, msg::SensingPubSubType>;
using CommandWriter = dds::TopicWriter<msg::Command, msg::CommandPubSubType>;
using StatusWriter = dds::TopicWriter<msg::AgentStatus, msg::AgentStatusPubSubType>;

dds::ParticipantOptions participant_options(const AgentOptions& options) {
  dds::ParticipantOptions p = options.participant;
  p.participant_id = dds::agent_participant_id(options.agent);
  p.name = "sextant-agent-" + std::to_string(options.agent);
  if (p.secure() && p.identity.empty()) p.identity = dds::security::agent_identity(options.agent);
  if (p.discovery == dds::Discovery::kServer) {
    throw InputError("--discovery server: the run's discovery server is the world; an agent "
                     "is its client (--discovery client) or discovers by simple");
  }
  return p;
}

msg::AgentState state_of(AgentState state) {
  switch (state) {
    case AgentState::kStarting:
      return msg::AGENT_STARTING;
    case AgentState::kReady:
      return msg::AGENT_READY;
    case AgentState::kStopping:
      break;
  }
  return msg::AGENT_STOPPING;
}

/// A Sensing sample, decoded by the logic against the spec it serves.
class DdsSensing : public ReceivedSensing {
 public:
  explicit DdsSensing(const msg::Sensing& sample) : sample_(sample) {}
  void decode(const AgentSpec& spec, std::uint64_t run, SensingRound& round) const override {
    dds::from_message(sample_, spec, run, round);
  }

 private:
  const msg::Sensing& sample_;
};

AgentLogicOptions logic_options(const AgentOptions& options) {
  AgentLogicOptions logic = options;
  // A quarter of the status writer's lease (its profile, deploy/profiles/topics.xml).
  const auto lease = dds::writer_qos(dds::TopicKind::kStatus, Mode::kLockstep).liveliness().lease_duration;
  logic.liveliness_period_s = (lease.seconds + lease.nanosec * 1e-9) / 4.0;
  return logic;
}

}  // namespace

struct DdsAgentTransport::Endpoints {
  /// Tells the logic when a participant is dropped (lease) or removed (goodbye).
  class ParticipantListener : public eprosima::fastdds::dds::DomainParticipantListener {
   public:
    explicit ParticipantListener(AgentLogic& logic) : logic_(logic) {}
    void on_participant_discovery(
        eprosima::fastdds::dds::DomainParticipant*,
        eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
      using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
      if (info.status != Status::DROPPED_PARTICIPANT &&
          info.status != Status::REMOVED_PARTICIPANT) {
        return;
      }
      logic_.on_participant_gone(dds::participant_of(info.info.m_guid.guidPrefix),
                                 info.status == Status::DROPPED_PARTICIPANT);
    }

   private:
    AgentLogic& logic_;
  };

  explicit Endpoints(const AgentOptions& options)
      : agent(options.agent),
        layout(options.participant.layout()),
        participant(participant_options(options)) {}

  const int agent;
  const dds::TopicLayout layout;
  dds::Participant participant;  // first member: destroyed after every endpoint
  std::unique_ptr<ParticipantListener> participant_listener;
  AgentLogic* logic = nullptr;
  std::unique_ptr<StatusWriter> status_writer;
  std::unique_ptr<SpecReader> spec_reader;
  std::unique_ptr<CommandWriter> command_writer;
  std::unique_ptr<SensingReader> sensing_reader;
  msg::Command command;  // the answer being written (the sensing callback only)
};

DdsAgentTransport::DdsAgentTransport(const AgentOptions& options)
    : endpoints_(std::make_unique<Endpoints>(options)) {
  Endpoints& e = *endpoints_;
  e.status_writer = std::make_unique<StatusWriter>(
      e.participant, dds::status_topic(e.agent, e.layout),
      dds::writer_qos(dds::TopicKind::kStatus, Mode::kLockstep));
}

DdsAgentTransport::~DdsAgentTransport() {
  stop_listening();
  close_control();
  endpoints_->status_writer.reset();
}

void DdsAgentTransport::listen(AgentLogic& logic) {
  Endpoints& e = *endpoints_;
  e.logic = &logic;
  // It hears only of participants coming and going (through the participant's JoinWatch).
  e.participant_listener = std::make_unique<Endpoints::ParticipantListener>(logic);
  e.participant.set_listener(e.participant_listener.get());
  e.spec_reader = std::make_unique<SpecReader>(
      e.participant, dds::spec_topic(e.agent, e.layout),
      dds::reader_qos(dds::TopicKind::kFormationSpec, Mode::kLockstep),
      [&e](const msg::FormationSpec& sample, const eprosima::fastdds::dds::SampleInfo& info) {
        if (sample.agent() != e.agent) return;  // the other agents' specs share the topic
        try {
          dds::SpecSample spec = dds::from_message(sample, e.agent);
          SpecReceived received{std::move(spec.spec), spec.agents, spec.run, spec.mode,
                                spec.finished};
          e.logic->on_spec(received, dds::participant_of(info.publication_handle));
        } catch (const InputError& error) {
          e.logic->on_rejected(error.what());
        }
      },
      [&e](const eprosima::fastdds::dds::LivelinessChangedStatus& status) {
        // The world's spec writer: its liveliness is the world's own (participants have no
        // lease, docs/reliability.md). Lapsed: cut off or dead; alive again: back.
        if (status.not_alive_count_change > 0) {
          e.logic->on_spec_liveliness(dds::participant_of(status.last_publication_handle), false);
        } else if (status.alive_count_change > 0) {
          e.logic->on_spec_liveliness(dds::participant_of(status.last_publication_handle), true);
        }
      });
}

void DdsAgentTransport::stop_listening() {
  Endpoints& e = *endpoints_;
  if (!e.participant_listener) return;
  e.participant.set_listener(nullptr);  // it is destroyed before the participant
  e.spec_reader.reset();
  e.participant_listener.reset();
}

void DdsAgentTransport::publish_status(const StatusReport& report) {
  Endpoints& e = *endpoints_;
  if (!e.status_writer) return;
  msg::AgentStatus status;
  status.agent(report.agent);
  status.run(report.run);
  status.last_step(report.last_step);
  status.commands(report.commands);
  status.rejected(report.rejected);
  status.state(state_of(report.state));
  status.pid(static_cast<int32_t>(report.pid));
  status.message(report.message);
  status.scheduling(report.scheduling);
  e.status_writer->write(status);
}

void DdsAgentTransport::assert_liveliness() {
  endpoints_->status_writer->get()->assert_liveliness();
}

void DdsAgentTransport::open_control(Mode mode) {
  Endpoints& e = *endpoints_;
  SEXTANT_DEMAND(e.logic != nullptr);
  e.command_writer = std::make_unique<CommandWriter>(
      e.participant, dds::command_topic(e.agent, e.layout),
      dds::writer_qos(dds::TopicKind::kCommand, mode));
  AgentLogic& logic = *e.logic;
  e.sensing_reader = std::make_unique<SensingReader>(
      e.participant, dds::sensing_topic(e.agent),
      dds::reader_qos(dds::TopicKind::kSensing, mode),
      [&logic](const msg::Sensing& sample, const eprosima::fastdds::dds::SampleInfo& info) {
        logic.on_sensing(DdsSensing(sample), dds::participant_of(info.publication_handle));
      },
      nullptr, [&logic](int current) { logic.on_sensing_matched(current); });
}

void DdsAgentTransport::close_control() {
  Endpoints& e = *endpoints_;
  e.sensing_reader.reset();
  e.command_writer.reset();
}

bool DdsAgentTransport::control_matched() const {
  const Endpoints& e = *endpoints_;
  return e.sensing_reader && e.sensing_reader->matched() > 0 && e.command_writer &&
         e.command_writer->matched() > 0;
}

bool DdsAgentTransport::write_command(std::uint64_t run, long step, int stage, const Twist& twist,
                                      double compute_time_s) {
  // Samples arrive one at a time on the receive thread: one command buffer, reused.
  Endpoints& e = *endpoints_;
  dds::fill_message(e.command, e.agent, run, step, stage, twist, compute_time_s);
  return e.command_writer->write(e.command);
}

AgentNode::AgentNode(const AgentOptions& options)
    : transport_(options), logic_(logic_options(options), transport_) {
  transport_.listen(logic_);
}

AgentNode::~AgentNode() {
  transport_.stop_listening();
  logic_.leave();
}

}  // namespace sextant::agent
