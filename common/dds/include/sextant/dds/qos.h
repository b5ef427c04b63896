#pragma once
// QoS per topic and mode, in one place (the table in docs/runtime.md is this file).
//
// | topic          | reliability            | durability      | history        |
// |----------------|------------------------|-----------------|----------------|
// | formation_spec | RELIABLE, liveliness AUTOMATIC lease 3 s | TRANSIENT_LOCAL | KEEP_LAST 1/agent |
// | sensing/<i>    | BEST_EFFORT; lockstep repeats unanswered rounds (WorldNode) | VOLATILE | KEEP_LAST 1 |
// | command        | BEST_EFFORT            | VOLATILE        | KEEP_LAST 1 (reader 64) |
// | agent_status   | RELIABLE, liveliness MANUAL_BY_TOPIC lease 1 s | TRANSIENT_LOCAL | KEEP_LAST 1/agent |
// | telemetry      | writer RELIABLE (readers may be BEST_EFFORT) | VOLATILE | KEEP_LAST 1 |
//
// Reliable writers send heartbeats every 100 ms (the 3 s default is far too slow for a control
// loop that loses a packet). Keyed topics lift the default limit of 10 instances. Sensing and
// command are bounded and unkeyed: data sharing (zero copy) between processes of one host. The mode
// argument is kept for QoS that may differ by mode; today both modes get the same.

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "sextant/model/scenario.h"

namespace sextant::dds {

enum class TopicKind { kFormationSpec, kSensing, kCommand, kStatus, kTelemetry };

/// Liveliness lease of every agent's status writer: an agent silent this long is lost. The
/// agent asserts it every kAgentLeaseSeconds / 4 (at most one main-loop poll later).
constexpr double kAgentLeaseSeconds = 1.0;
/// Liveliness lease of the world's spec writer (AUTOMATIC: asserted by its participant): an
/// agent that has not heard from its world this long is cut off from it (a partition, or a
/// dead world). Participants have no lease of their own (deploy/profiles, docs/reliability.md).
constexpr double kWorldLeaseSeconds = 3.0;
/// History of the world's command reader (unkeyed: one instance for every agent's answers).
constexpr int kCommandReaderDepth = 64;
/// Heartbeat period of reliable writers (status, spec, telemetry; sensing and commands are
/// best effort). Every timer tick is a wake-up of every process: at 20 ms, 256 idle agents
/// took more than half of this 2-core machine while starting (docs/performance.md, "Scale").
constexpr double kHeartbeatSeconds = 0.100;

eprosima::fastdds::dds::DataWriterQos writer_qos(TopicKind topic, Mode mode);
eprosima::fastdds::dds::DataReaderQos reader_qos(TopicKind topic, Mode mode);
/// Telemetry for an observer that must never slow the world down.
eprosima::fastdds::dds::DataReaderQos observer_reader_qos();

}  // namespace sextant::dds
