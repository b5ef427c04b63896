#pragma once
// QoS per topic, from the topic profiles (deploy/profiles/topics.xml, built into sextant::dds;
// a participant profile file may define its own of the same names): the table of
// docs/runtime.md, "QoS", is that file. Code adds only what a profile cannot say (qos.cpp).

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "sextant/model/scenario.h"

namespace sextant::dds {

enum class TopicKind { kFormationSpec, kSensing, kCommand, kStatus, kTelemetry };

/// The QoS of `topic`'s writers and readers (profiles sextant.<topic>.writer / .reader); throws
/// InputError when the profile file given defines some of the topic profiles but not this one.
/// The mode is kept for QoS that may differ by mode; today both modes get the same.
eprosima::fastdds::dds::DataWriterQos writer_qos(TopicKind topic, Mode mode);
eprosima::fastdds::dds::DataReaderQos reader_qos(TopicKind topic, Mode mode);
/// Telemetry for an observer that must never slow the world down.
eprosima::fastdds::dds::DataReaderQos observer_reader_qos();

}  // namespace sextant::dds
