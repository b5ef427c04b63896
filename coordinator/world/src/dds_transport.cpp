#include "sextant/world/dds_transport.h"

#include <sextant/msg/commandPubSubTypes.h>
#include <sextant/msg/formation_specPubSubTypes.h>
#include <sextant/msg/sensingPubSubTypes.h>
#include <sextant/msg/statusPubSubTypes.h>
#include <sextant/msg/telemetryPubSubTypes.h>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>

#include "sextant/base/error.h"
#include "sextant/dds/convert.h"
#include "sextant/dds/endpoints.h"
#include "sextant/dds/qos.h"
#include "sextant/dds/security.h"
#include "sextant/dds/sender.h"
#include "sextant/dds/topics.h"

namespace sextant::world {

namespace {

using SpecWriter = dds::TopicWriter<msg::FormationSpec, msg::FormationSpecPubSubType>;
using SensingWriter = dds::TopicWriter<msg::Sensing, msg::SensingPubSubType>;
using TelemetryWriter = dds::TopicWriter<msg::Telemetry, msg::TelemetryPubSubType>;
using CommandReader = dds::TopicReader<msg::Command, msg::CommandPubSubType>;
using StatusReader = dds::TopicReader<msg::AgentStatus, msg::AgentStatusPubSubType>;

AgentState state_of(msg::AgentState state) {
  switch (state) {
    case msg::AGENT_READY:
      return AgentState::kReady;
    case msg::AGENT_STOPPING:
      return AgentState::kStopping;
    default:
      return AgentState::kStarting;
  }
}

/// How long a leaving world waits for the agents to acknowledge the end of the run.
const eprosima::fastrtps::Duration_t kGoodbyeAckTimeout{1, 0};

/// A sample as Fast DDS serialises it for the wire: CDR behind the encapsulation header.
/// Serialised straight into the string handed to the recorder (one allocation per recorded
/// sample, not a payload buffer and a copy).
template <class PubSubType, class Sample>
std::string serialized(PubSubType& type, Sample& sample) {
  std::string cdr(type.getSerializedSizeProvider(&sample)(), '\0');  // alignment padding: zeros
  struct Borrowed : eprosima::fastrtps::rtps::SerializedPayload_t {
    ~Borrowed() { data = nullptr; }  // the string's buffer: not the payload's to free
  } payload;
  payload.data = reinterpret_cast<eprosima::fastrtps::rtps::octet*>(cdr.data());
  payload.max_size = static_cast<uint32_t>(cdr.size());
  if (!type.serialize(&sample, &payload)) return {};
  cdr.resize(payload.length);
  return cdr;
}

dds::ParticipantOptions world_participant(dds::ParticipantOptions options) {
  options.participant_id = dds::kWorldParticipantId;
  options.name = "sextant-world";
  if (options.secure() && options.identity.empty()) options.identity = dds::security::kWorldIdentity;
  return options;
}

}  // namespace

struct DdsWorldTransport::Endpoints {
  Endpoints(const Scenario& s, const dds::ParticipantOptions& options)
      : scenario(s),
        participant((dds::require_fits_topics(s), world_participant(options))),
        sensing_samples(static_cast<size_t>(s.agents())) {}

  const Scenario& scenario;
  dds::Participant participant;  // declared before every endpoint: destroyed after them
  // One status reader, command reader and spec writer for every agent in a plain run; one
  // per agent (its own topic, topics.h) in a secure run: `slot(agent)` picks it.
  std::vector<std::unique_ptr<StatusReader>> status_readers;
  std::vector<std::unique_ptr<CommandReader>> command_readers;
  std::vector<std::unique_ptr<SensingWriter>> sensing_writers;
  std::unique_ptr<TelemetryWriter> telemetry_writer;
  std::vector<std::unique_ptr<SpecWriter>> spec_writers;
  dds::TopicLayout layout = dds::TopicLayout::kShared;
  size_t slot(int agent) const {
    return layout == dds::TopicLayout::kShared ? 0 : static_cast<size_t>(agent);
  }
  int topics_per_kind() const {
    return layout == dds::TopicLayout::kShared ? 1 : scenario.agents();
  }
  std::vector<msg::Sensing> sensing_samples;  // reused every round: no per-step allocation
  std::vector<msg::FormationSpec> specs;       // as published, sent again at the end
  std::uint64_t run = 0;
  // run.mcap's /dds channels: who hears the samples, and their serialisers (stateless).
  std::atomic<SampleTap*> tap{nullptr};
  msg::SensingPubSubType sensing_type;
  msg::CommandPubSubType command_type;
};

DdsWorldTransport::DdsWorldTransport(const Scenario& scenario,
                                     const dds::ParticipantOptions& participant,
                                     std::uint64_t run, WorldEvents& events)
    : endpoints_(std::make_unique<Endpoints>(scenario, participant)) {
  Endpoints& e = *endpoints_;
  e.run = run;
  const Mode mode = scenario.runtime.mode;
  const int dimension = scenario.dimension();
  e.layout = participant.layout();
  // Readers first, so that no READY status or early command is missed.
  for (int k = 0; k < e.topics_per_kind(); ++k) {
    e.status_readers.push_back(std::make_unique<StatusReader>(
        e.participant, dds::status_topic(k, e.layout),
        dds::reader_qos(dds::TopicKind::kStatus, mode),
        [&events](const msg::AgentStatus& s, const eprosima::fastdds::dds::SampleInfo& info) {
          StatusSample status;
          status.agent = s.agent();
          status.run = s.run();
          status.state = state_of(s.state());
          status.pid = s.pid();
          status.scheduling = s.scheduling();
          status.rejected = s.rejected();
          events.on_status(status, dds::writer_of(info.publication_handle));
        },
        [&events](const eprosima::fastdds::dds::LivelinessChangedStatus& s) {
          // Lost: the writer's lease expired (alive -> not alive) or it left while alive.
          // Back: it became alive again. A writer removed after it was already not alive
          // changes nothing.
          const bool lost = s.not_alive_count_change > 0 || s.alive_count_change < 0;
          const bool back = s.alive_count_change > 0;
          events.on_liveliness(dds::writer_of(s.last_publication_handle), lost, back);
        }));
  }
  for (int k = 0; k < e.topics_per_kind(); ++k) {
    e.command_readers.push_back(std::make_unique<CommandReader>(
        e.participant, dds::command_topic(k, e.layout),
        dds::reader_qos(dds::TopicKind::kCommand, mode),
        [&events, &e, dimension](const msg::Command& c,
                                 const eprosima::fastdds::dds::SampleInfo& info) {
          // One sample per receive thread, reused: the twist is decoded into the storage of the
          // command the world last replaced (LatestCommands::offer swaps), so a command
          // allocates nothing (world_allocations_test).
          thread_local CommandSample command;
          command.cdr.clear();
          if (SampleTap* tap = e.tap.load(); tap && tap->wants(static_cast<long>(c.step()))) {
            command.cdr = serialized(e.command_type, const_cast<msg::Command&>(c));
          }
          try {
            dds::twist_from_message(c, dimension, command.twist);
          } catch (const InputError& error) {
            events.on_rejected(error.what());
            return;
          }
          command.agent = c.agent();
          command.run = c.run();
          command.step = static_cast<long>(c.step());
          command.stage = c.stage();
          command.compute_time_s = c.compute_time_s();
          command.writer = dds::writer_of(info.publication_handle);
          events.on_command(std::move(command));
        }));
  }
  for (int i = 0; i < scenario.agents(); ++i) {
    e.sensing_writers.push_back(std::make_unique<SensingWriter>(
        e.participant, dds::sensing_topic(i), dds::writer_qos(dds::TopicKind::kSensing, mode)));
  }
  e.telemetry_writer = std::make_unique<TelemetryWriter>(
      e.participant, dds::kTelemetryTopic, dds::writer_qos(dds::TopicKind::kTelemetry, mode));
  for (int k = 0; k < e.topics_per_kind(); ++k) {
    e.spec_writers.push_back(std::make_unique<SpecWriter>(
        e.participant, dds::spec_topic(k, e.layout),
        dds::writer_qos(dds::TopicKind::kFormationSpec, mode)));
  }
}

DdsWorldTransport::~DdsWorldTransport() {
  // Endpoints before the participant; readers first (their callbacks reach the world).
  Endpoints& e = *endpoints_;
  e.command_readers.clear();
  e.status_readers.clear();
  // The run is over: say so reliably before leaving. The participant's own goodbye is one
  // best-effort datagram that a lossy link loses, and an agent that misses it sees the world's
  // lease expire as if a partition had cut it off (it waits for the world to come back,
  // agent/world_watch.h). Every spec goes out again with `finished` set (RELIABLE), and the
  // agents' acks are awaited for a bounded time: a dead agent's reader may still be matched.
  // (Disposing the instances instead reached no reader in another process with Fast DDS
  // 2.9.1 here: never acknowledged, never delivered.)
  for (msg::FormationSpec& spec : e.specs) {
    spec.finished(true);
    if (!e.spec_writers[e.slot(spec.agent())]->write(spec)) {
      spdlog::warn("world: could not tell agent {} that the run is over", spec.agent());
    }
  }
  // One bound for all the writers together (one per agent in a secure run).
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::seconds(kGoodbyeAckTimeout.seconds);
  bool acknowledged = true;
  for (const auto& writer : e.spec_writers) {
    const auto left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now());
    const eprosima::fastrtps::Duration_t wait(std::max(0.0, left.count()));
    acknowledged = writer->get()->wait_for_acknowledgments(wait) == ReturnCode_t::RETCODE_OK &&
                   acknowledged;
  }
  if (!acknowledged) {
    spdlog::warn("world: not every agent acknowledged the end of the run within {} s",
                 kGoodbyeAckTimeout.seconds);
  }
  e.spec_writers.clear();
  e.telemetry_writer.reset();
  e.sensing_writers.clear();
}

void DdsWorldTransport::publish_specs(const std::vector<AgentSpec>& specs, std::uint64_t run,
                                      Mode mode) {
  Endpoints& e = *endpoints_;
  e.specs.clear();
  for (const AgentSpec& spec : specs) {
    e.specs.push_back(dds::to_message(spec, e.scenario.agents(), run, mode));
    if (!e.spec_writers[e.slot(spec.agent)]->write(e.specs.back())) {
      throw dds::DdsError("cannot publish the formation spec of agent " +
                          std::to_string(spec.agent));
    }
  }
}

void DdsWorldTransport::prepare_sensing(int agent, long step, int stage, double t,
                                        const std::vector<NeighbourMeasurement>& measurements,
                                        const Eigen::MatrixXd& compass) {
  Endpoints& e = *endpoints_;
  dds::fill_message(e.sensing_samples[agent], agent, e.run, step, stage, t,
                    e.scenario.dimension(), measurements, compass);
}

bool DdsWorldTransport::send_sensing(int agent) {
  Endpoints& e = *endpoints_;
  msg::Sensing& sample = e.sensing_samples[agent];
  const bool written = e.sensing_writers[agent]->write(sample);
  if (SampleTap* tap = e.tap.load(); written && tap && tap->wants(static_cast<long>(sample.step()))) {
    tap->sensing(static_cast<long>(sample.step()), sample.t(), serialized(e.sensing_type, sample));
  }
  return written;
}

void DdsWorldTransport::set_sample_tap(SampleTap* tap) { endpoints_->tap.store(tap); }

void DdsWorldTransport::publish_telemetry(const WorldState& state, long step, long steps,
                                          double t, double bearing_error, double sync_error,
                                          bool finished) {
  Endpoints& e = *endpoints_;
  msg::Telemetry sample =
      dds::to_telemetry(state, e.run, step, steps, t, bearing_error, sync_error);
  sample.scenario(e.scenario.name);
  sample.mode(mode_name(e.scenario.runtime.mode));
  sample.finished(finished);
  e.telemetry_writer->write(sample);
}

bool DdsWorldTransport::sensing_matched(int agent) const {
  return endpoints_->sensing_writers[agent]->matched() > 0;
}

int DdsWorldTransport::command_writers() const {
  int matched = 0;
  for (const auto& reader : endpoints_->command_readers) matched += reader->matched();
  return matched;
}

int DdsWorldTransport::domain() const { return endpoints_->participant.domain(); }

}  // namespace sextant::world
