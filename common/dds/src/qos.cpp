#include "sextant/dds/qos.h"

#include <fastdds/rtps/common/LocatorWithMask.hpp>
#include <fastrtps/attributes/PublisherAttributes.h>
#include <fastrtps/attributes/SubscriberAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <mutex>
#include <string>

#include "sextant/base/error.h"
#include "sextant/dds/participant.h"
#include "topic_profiles.h"

namespace sextant::dds {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::PublisherAttributes;
using eprosima::fastrtps::SubscriberAttributes;
using eprosima::fastrtps::xmlparser::XMLP_ret;
using eprosima::fastrtps::xmlparser::XMLProfileManager;

namespace {

const char* topic_name(TopicKind topic) {
  switch (topic) {
    case TopicKind::kFormationSpec:
      return "formation_spec";
    case TopicKind::kSensing:
      return "sensing";
    case TopicKind::kCommand:
      return "command";
    case TopicKind::kStatus:
      return "agent_status";
    case TopicKind::kTelemetry:
      break;
  }
  return "telemetry";
}

/// The topic profiles are those of the participant profile file when it has them (a user's own
/// QoS), else the ones built in (deploy/profiles/topics.xml). Loaded once, before the first
/// QoS is read; a participant loads its profile file before it makes any endpoint.
void ensure_topic_profiles() {
  static std::once_flag once;
  std::call_once(once, [] {
    PublisherAttributes probe;
    if (XMLProfileManager::fillPublisherAttributes("sextant.sensing.writer", probe, false) ==
        XMLP_ret::XML_OK) {
      return;
    }
    const std::string& xml = builtin_topic_profiles();
    if (XMLProfileManager::loadXMLString(xml.c_str(), xml.size()) != XMLP_ret::XML_OK) {
      throw DdsError("the built-in topic profiles (deploy/profiles/topics.xml) do not parse");
    }
  });
}

PublisherAttributes writer_profile(const std::string& name) {
  ensure_topic_profiles();
  PublisherAttributes attributes;
  if (XMLProfileManager::fillPublisherAttributes(name, attributes, false) != XMLP_ret::XML_OK) {
    throw InputError("no DDS data_writer profile '" + name +
                     "' (deploy/profiles/topics.xml names every one)");
  }
  return attributes;
}

SubscriberAttributes reader_profile(const std::string& name) {
  ensure_topic_profiles();
  SubscriberAttributes attributes;
  if (XMLProfileManager::fillSubscriberAttributes(name, attributes, false) != XMLP_ret::XML_OK) {
    throw InputError("no DDS data_reader profile '" + name +
                     "' (deploy/profiles/topics.xml names every one)");
  }
  return attributes;
}

/// What a profile says of an endpoint, over the default QoS (the policies topics.xml sets;
/// every other one keeps Fast DDS's default).
template <class Qos, class Attributes>
void apply_common(Qos& qos, const Attributes& profile) {
  qos.reliability().kind = profile.qos.m_reliability.kind;
  qos.durability().kind = profile.qos.m_durability.kind;
  qos.liveliness().kind = profile.qos.m_liveliness.kind;
  qos.liveliness().lease_duration = profile.qos.m_liveliness.lease_duration;
  qos.history() = profile.topic.historyQos;
  qos.resource_limits() = profile.topic.resourceLimitsQos;
  qos.endpoint().history_memory_policy = profile.historyMemoryPolicy;
  qos.data_sharing() = profile.qos.data_sharing;
}

}  // namespace

dds::DataWriterQos writer_qos(TopicKind topic, Mode /*mode: the same QoS in both modes*/) {
  const PublisherAttributes profile =
      writer_profile(std::string("sextant.") + topic_name(topic) + ".writer");
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  apply_common(qos, profile);
  qos.liveliness().announcement_period = profile.qos.m_liveliness.announcement_period;
  qos.publish_mode().kind = profile.qos.m_publishMode.kind;
  qos.reliable_writer_qos().times.heartbeatPeriod = profile.times.heartbeatPeriod;
  // What a profile cannot say (Fast DDS 2.9.1's XML names UDP external locators only): Fast DDS
  // 2.9.1 sends every sample of a BEST_EFFORT writer twice to a reader on the same host, over
  // SHM and over UDP: StatelessWriter::matched_reader_add filters the reader's locators against
  // the writer's own listening locators, which only reliable writers have (fixed upstream by
  // eProsima/Fast-DDS#3656). An SHM entry at externality 0, cost 0 lets the filter keep the SHM
  // locators of a same-host reader and drop its UDP ones; a reader on another host announces no
  // usable SHM locator and keeps its UDP ones. Reliable writers replace this entry with their
  // listening locators (the same outcome).
  eprosima::fastdds::rtps::LocatorWithMask shm;
  shm.kind = LOCATOR_KIND_SHM;
  shm.mask(128);
  qos.endpoint().external_unicast_locators[0][0].push_back(shm);
  return qos;
}

dds::DataReaderQos reader_qos(TopicKind topic, Mode /*mode*/) {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  apply_common(qos, reader_profile(std::string("sextant.") + topic_name(topic) + ".reader"));
  return qos;
}

dds::DataReaderQos observer_reader_qos() {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  apply_common(qos, reader_profile("sextant.telemetry.observer"));
  return qos;
}

}  // namespace sextant::dds
