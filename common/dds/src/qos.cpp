#include "sextant/dds/qos.h"

#include <fastdds/rtps/common/LocatorWithMask.hpp>


namespace sextant::dds {

namespace dds = eprosima::fastdds::dds;

namespace {

eprosima::fastrtps::Duration_t seconds(double s) { return eprosima::fastrtps::Duration_t(s); }

bool keyed(TopicKind topic) {
  return topic == TopicKind::kFormationSpec || topic == TopicKind::kStatus;
}

/// Sensing and command are bounded, unkeyed types: with preallocated writer memory Fast DDS
/// delivers them by data sharing (DataSharingQosPolicy AUTO, the default) to readers on the
/// same host, and through the transports to readers elsewhere.
bool data_shared(TopicKind topic) {
  return topic == TopicKind::kSensing || topic == TopicKind::kCommand;
}

bool reliable(TopicKind topic) {
  // Sensing and command are BEST_EFFORT in both modes. Realtime: a late sample is worth less
  // than the next one. Lockstep: the world repeats a round's sensing to every agent that has
  // not answered within WorldNode::kResendPeriod and an agent answers a repeated sample again,
  // so a lost sample costs one resend period; DDS reliability would cost heartbeats,
  // ACKNACKs and timer wake-ups on every sample (docs/performance.md, "Distributed runtime").
  return topic != TopicKind::kSensing && topic != TopicKind::kCommand;
}

bool transient_local(TopicKind topic) {
  // The spec must reach an agent that (re)starts late; the status lets the world see agents
  // that became ready before it subscribed. Everything else is meaningful only when fresh.
  return topic == TopicKind::kFormationSpec || topic == TopicKind::kStatus;
}

template <class Qos>
void common(Qos& qos, TopicKind topic) {
  qos.reliability().kind =
      reliable(topic) ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = transient_local(topic) ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                 : dds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  if (data_shared(topic)) {
    // Data sharing needs a bounded payload: preallocated at the type's maximum size.
    qos.endpoint().history_memory_policy =
        eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  } else {
    // Unbounded sequences make the generated max size large (100 elements each); allocate
    // per sample instead of preallocating that much, and keep few samples.
    qos.endpoint().history_memory_policy =
        eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  }
  qos.resource_limits().allocated_samples = keyed(topic) ? 8 : 2;
  if (keyed(topic)) {
    qos.resource_limits().max_instances = 0;  // unlimited (default 10 < agents)
    qos.resource_limits().max_samples = 0;
    qos.resource_limits().max_samples_per_instance = 1;
  }
}

}  // namespace

dds::DataWriterQos writer_qos(TopicKind topic, Mode /*mode: the same QoS in both modes*/) {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  common(qos, topic);
  if (topic == TopicKind::kTelemetry) qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  qos.reliable_writer_qos().times.heartbeatPeriod = seconds(kHeartbeatSeconds);
  qos.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  // Fast DDS 2.9.1 sends every sample of a BEST_EFFORT writer twice to a reader on the same
  // host, over SHM and over UDP: StatelessWriter::matched_reader_add filters the reader's
  // locators against the writer's own listening locators, which only reliable writers have
  // (fixed upstream by eProsima/Fast-DDS#3656). An SHM entry at externality 0, cost 0 lets
  // the filter keep the SHM locators of a same-host reader and drop its UDP ones; a reader on
  // another host announces no usable SHM locator and keeps its UDP ones. Reliable writers
  // replace this entry with their listening locators (the same outcome).
  eprosima::fastdds::rtps::LocatorWithMask shm;
  shm.kind = LOCATOR_KIND_SHM;
  shm.mask(128);
  qos.endpoint().external_unicast_locators[0][0].push_back(shm);
  if (topic == TopicKind::kStatus) {
    // Asserted by the agent's own main loop (AgentNode::run), so that a hung agent is lost
    // as surely as a dead one.
    qos.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    qos.liveliness().lease_duration = seconds(kAgentLeaseSeconds);
    qos.liveliness().announcement_period = seconds(kAgentLeaseSeconds / 4.0);
  }
  if (topic == TopicKind::kFormationSpec) {
    // The world's own liveliness as its agents see it (WorldWatch): asserted by its
    // participant, six times a lease.
    qos.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
    qos.liveliness().lease_duration = seconds(kWorldLeaseSeconds);
    qos.liveliness().announcement_period = seconds(kWorldLeaseSeconds / 6.0);
  }
  return qos;
}

dds::DataReaderQos reader_qos(TopicKind topic, Mode /*mode*/) {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  common(qos, topic);
  if (topic == TopicKind::kTelemetry) qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  if (topic == TopicKind::kStatus) {
    qos.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    qos.liveliness().lease_duration = seconds(kAgentLeaseSeconds);
  }
  if (topic == TopicKind::kFormationSpec) {
    qos.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
    qos.liveliness().lease_duration = seconds(kWorldLeaseSeconds);
  }
  if (topic == TopicKind::kCommand) {
    // One unkeyed topic for the commands of every agent: a round's answers may arrive
    // together, keep them all until the listener takes them.
    qos.history().depth = kCommandReaderDepth;
    qos.resource_limits().allocated_samples = kCommandReaderDepth;
  }
  return qos;
}

dds::DataReaderQos observer_reader_qos() {
  dds::DataReaderQos qos = reader_qos(TopicKind::kTelemetry, Mode::kRealtime);
  qos.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  return qos;
}

}  // namespace sextant::dds
