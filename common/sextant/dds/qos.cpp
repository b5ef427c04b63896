#include "sextant/dds/qos.h"

namespace sextant::dds {

namespace dds = eprosima::fastdds::dds;

namespace {

eprosima::fastrtps::Duration_t seconds(double s) { return eprosima::fastrtps::Duration_t(s); }

bool keyed(TopicKind topic) {
  return topic == TopicKind::kFormationSpec || topic == TopicKind::kCommand ||
         topic == TopicKind::kStatus;
}

bool reliable(TopicKind topic, Mode mode) {
  switch (topic) {
    case TopicKind::kSensing:
    case TopicKind::kCommand:
      // Lockstep waits for every answer: a lost sample must be repaired, not skipped. In
      // realtime a late sample is worth less than the next one.
      return mode == Mode::kLockstep;
    default:
      return true;
  }
}

bool transient_local(TopicKind topic) {
  // The spec must reach an agent that (re)starts late; the status lets the world see agents
  // that became ready before it subscribed. Everything else is meaningful only when fresh.
  return topic == TopicKind::kFormationSpec || topic == TopicKind::kStatus;
}

template <class Qos>
void common(Qos& qos, TopicKind topic, Mode mode) {
  qos.reliability().kind =
      reliable(topic, mode) ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = transient_local(topic) ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                 : dds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  // Unbounded sequences make the generated max size large (100 elements each); allocate per
  // sample instead of preallocating that much, and keep few samples.
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  qos.resource_limits().allocated_samples = keyed(topic) ? 8 : 2;
  if (keyed(topic)) {
    qos.resource_limits().max_instances = 0;  // unlimited (default 10 < agents)
    qos.resource_limits().max_samples = 0;
    qos.resource_limits().max_samples_per_instance = 1;
  }
}

}  // namespace

dds::DataWriterQos writer_qos(TopicKind topic, Mode mode) {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  common(qos, topic, mode);
  if (topic == TopicKind::kTelemetry) qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  qos.reliable_writer_qos().times.heartbeatPeriod = seconds(kHeartbeatSeconds);
  if (topic == TopicKind::kSensing || topic == TopicKind::kCommand) {
    // No heartbeat piggybacked on the samples: with KEEP_LAST 1 Fast DDS 2.9 adds one to
    // nearly every sample, and each one costs an ACKNACK back and a wake-up of the event and
    // receive threads on both sides, several per agent and lockstep step. Still RELIABLE: the
    // periodic heartbeat (kHeartbeatSeconds) finds and repairs a lost sample.
    qos.reliable_writer_qos().disable_heartbeat_piggyback = true;
  }
  qos.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  if (topic == TopicKind::kStatus) {
    // Asserted by the agent's own main loop (AgentNode::run), so that a hung agent is lost
    // as surely as a dead one.
    qos.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    qos.liveliness().lease_duration = seconds(kAgentLeaseSeconds);
    qos.liveliness().announcement_period = seconds(kAgentLeaseSeconds / 4.0);
  }
  return qos;
}

dds::DataReaderQos reader_qos(TopicKind topic, Mode mode) {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  common(qos, topic, mode);
  if (topic == TopicKind::kTelemetry) qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  if (topic == TopicKind::kStatus) {
    qos.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    qos.liveliness().lease_duration = seconds(kAgentLeaseSeconds);
  }
  return qos;
}

dds::DataReaderQos observer_reader_qos() {
  dds::DataReaderQos qos = reader_qos(TopicKind::kTelemetry, Mode::kRealtime);
  qos.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  return qos;
}

}  // namespace sextant::dds
