// The QoS of every topic as the built-in profiles give them (deploy/profiles/topics.xml): the
// table of docs/runtime.md, "QoS", pinned here so that an edit of the profiles that changes the
// runtime's behaviour fails a test instead of passing unseen.
#include "sextant/dds/qos.h"

#include <gtest/gtest.h>

namespace sextant::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
using eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;

struct Expected {
  TopicKind topic;
  fdds::ReliabilityQosPolicyKind reliability;
  fdds::DurabilityQosPolicyKind durability;
  int writer_depth, reader_depth;
  bool keyed;      // unlimited instances, one sample each
  bool preallocated;  // bounded type: preallocated, and data sharing OFF (topics.xml says why)
  fdds::LivelinessQosPolicyKind liveliness;
  double lease_s;  // 0: infinite (Fast DDS's default)
};

const Expected kTable[] = {
    {TopicKind::kFormationSpec, fdds::RELIABLE_RELIABILITY_QOS,
     fdds::TRANSIENT_LOCAL_DURABILITY_QOS, 1, 1, true, false, fdds::AUTOMATIC_LIVELINESS_QOS, 3.0},
    {TopicKind::kSensing, fdds::BEST_EFFORT_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 1, 1,
     false, true, fdds::AUTOMATIC_LIVELINESS_QOS, 0.0},
    {TopicKind::kCommand, fdds::BEST_EFFORT_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 1, 64,
     false, true, fdds::AUTOMATIC_LIVELINESS_QOS, 0.0},
    {TopicKind::kStatus, fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS, 1,
     1, true, false, fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS, 1.0},
    {TopicKind::kTelemetry, fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 1, 1,
     false, false, fdds::AUTOMATIC_LIVELINESS_QOS, 0.0},
};

double seconds(const Duration_t& d) { return d.seconds + d.nanosec * 1e-9; }

template <class Qos>
void expect_endpoint(const Qos& qos, const Expected& e, int depth) {
  EXPECT_EQ(qos.reliability().kind, e.reliability);
  EXPECT_EQ(qos.durability().kind, e.durability);
  EXPECT_EQ(qos.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(qos.history().depth, depth);
  if (e.keyed) {
    EXPECT_EQ(qos.resource_limits().max_instances, 0);  // unlimited
    EXPECT_EQ(qos.resource_limits().max_samples, 0);
    EXPECT_EQ(qos.resource_limits().max_samples_per_instance, 1);
    EXPECT_EQ(qos.resource_limits().allocated_samples, 8);
  } else {
    EXPECT_EQ(qos.resource_limits().allocated_samples, depth == 1 ? 2 : depth);
  }
  EXPECT_EQ(qos.endpoint().history_memory_policy,
            e.preallocated ? PREALLOCATED_WITH_REALLOC_MEMORY_MODE : DYNAMIC_REUSABLE_MEMORY_MODE);
  EXPECT_EQ(qos.liveliness().kind, e.liveliness);
  if (e.lease_s > 0.0) {
    EXPECT_DOUBLE_EQ(seconds(qos.liveliness().lease_duration), e.lease_s);
  } else {
    EXPECT_EQ(qos.liveliness().lease_duration, eprosima::fastrtps::c_TimeInfinite);
  }
  // The types of the unbounded topics cannot be data-shared anyway (AUTO leaves them to the
  // transports); the bounded ones could, and must not be (a killed agent's held mutex).
  EXPECT_EQ(qos.data_sharing().kind(), e.preallocated ? fdds::OFF : fdds::AUTO);
}

TEST(TopicQos, EveryTopicHasTheQosOfTheTable) {
  for (const Expected& e : kTable) {
    for (Mode mode : kModes) {
      SCOPED_TRACE(static_cast<int>(e.topic));
      const fdds::DataWriterQos w = writer_qos(e.topic, mode);
      expect_endpoint(w, e, e.writer_depth);
      EXPECT_EQ(w.publish_mode().kind, fdds::SYNCHRONOUS_PUBLISH_MODE);
      EXPECT_DOUBLE_EQ(seconds(w.reliable_writer_qos().times.heartbeatPeriod), 0.1);
      if (e.lease_s > 0.0) {
        // Asserted four (agent status) or six (the world's spec) times a lease.
        const double period = seconds(w.liveliness().announcement_period);
        EXPECT_DOUBLE_EQ(period, e.topic == TopicKind::kStatus ? 0.25 : 0.5);
      }
      // What code adds: the SHM external locator that keeps a same-host best-effort reader
      // on SHM only (qos.cpp).
      ASSERT_EQ(w.endpoint().external_unicast_locators.count(0), 1u);
      EXPECT_EQ(w.endpoint().external_unicast_locators.at(0).at(0).size(), 1u);
      expect_endpoint(reader_qos(e.topic, mode), e, e.reader_depth);
    }
  }
}

TEST(TopicQos, ObserversReadTelemetryBestEffort) {
  const fdds::DataReaderQos observer = observer_reader_qos();
  EXPECT_EQ(observer.reliability().kind, fdds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(observer.durability().kind, fdds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(observer.history().depth, 1);
  // A reliable writer matches a best-effort reader (request <= offer).
  EXPECT_EQ(writer_qos(TopicKind::kTelemetry, Mode::kRealtime).reliability().kind,
            fdds::RELIABLE_RELIABILITY_QOS);
}

}  // namespace
}  // namespace sextant::dds
