// Samples on the wire: exact conversion (lockstep equals sim because no double is altered) and
// rejection of bad samples (wrong sizes, NaN, wrong agent id) with an error, never a crash.
// The last test runs a real AgentNode against a fake world on its own DDS domain (loopback).
#include <gtest/gtest.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include <sextant/msg/commandPubSubTypes.h>
#include <sextant/msg/formation_specPubSubTypes.h>
#include <sextant/msg/sensingPubSubTypes.h>
#include <sextant/msg/statusPubSubTypes.h>

#include "agent_node.h"
#include "sextant/app/process.h"
#include "sextant/base/error.h"
#include "sextant/dds/convert.h"
#include "sextant/dds/endpoints.h"
#include "sextant/dds/participant.h"
#include "sextant/dds/qos.h"
#include "sextant/dds/topics.h"
#include "sextant/formats/scenario_file.h"

namespace sextant::dds {
namespace {

constexpr int kDomain = 40;  // this test's own domain (tests/CMakeLists.txt lists them)

AgentSpec two_neighbour_spec() {
  AgentSpec spec;
  spec.agent = 0;
  spec.dimension = 3;
  spec.law = Law::kFrameless;
  spec.targets = {{1, Eigen::Vector3d(1, 0, 0)}, {2, Eigen::Vector3d(0, 1, 0)}};
  return spec;
}

std::vector<NeighbourMeasurement> measurements() {
  NeighbourMeasurement a;
  a.neighbour = 1;
  a.g_B = Eigen::Vector3d(0.6, 0.8, 0.0) / 1.0000000000000002;
  a.R_B_Bj = Eigen::Matrix3d::Identity() * 0.9999999999999999;
  a.R_B_Bj(0, 1) = 1e-300;
  NeighbourMeasurement b = a;
  b.neighbour = 2;
  b.g_B = Eigen::Vector3d(std::nextafter(0.0, 1.0), 1.0 / 3.0, -0.0);
  return {a, b};
}

TEST(DdsSamples, SensingRoundTripIsBitExact) {
  const AgentSpec spec = two_neighbour_spec();
  const auto sent = measurements();
  const msg::Sensing m = to_message(0, 7, 12, 0, 0.12, 3, sent, Eigen::MatrixXd());
  const SensingRound round = from_message(m, spec, 7);
  ASSERT_EQ(round.measurements.size(), sent.size());
  for (size_t k = 0; k < sent.size(); ++k) {
    EXPECT_EQ(round.measurements[k].neighbour, sent[k].neighbour);
    for (int r = 0; r < 3; ++r) {
      EXPECT_EQ(std::memcmp(&round.measurements[k].g_B(r), &sent[k].g_B(r), sizeof(double)), 0);
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(std::memcmp(&round.measurements[k].R_B_Bj(r, c), &sent[k].R_B_Bj(r, c),
                              sizeof(double)), 0);
      }
    }
  }
  EXPECT_EQ(round.step, 12);
}

TEST(DdsSamples, SpecRoundTrip) {
  const AgentSpec spec = two_neighbour_spec();
  const SpecSample back = from_message(to_message(spec, 3, 9, Mode::kRealtime), 0);
  EXPECT_EQ(back.run, 9u);
  EXPECT_EQ(back.mode, Mode::kRealtime);
  ASSERT_EQ(back.spec.targets.size(), 2u);
  EXPECT_EQ(back.spec.targets[1].g_star, spec.targets[1].g_star);
  EXPECT_FALSE(back.finished);
  msg::FormationSpec last = to_message(spec, 3, 9, Mode::kRealtime);
  last.finished(true);  // the world's last word (docs/reliability.md)
  EXPECT_TRUE(from_message(last, 0).finished);
}

TEST(DdsSamples, BadSensingIsRejected) {
  const AgentSpec spec = two_neighbour_spec();
  auto good = [&] { return to_message(0, 7, 1, 0, 0.01, 3, measurements(), Eigen::MatrixXd()); };
  msg::Sensing m = good();
  m.neighbours()[0].g_B().pop_back();
  EXPECT_THROW(from_message(m, spec, 7), InputError);  // wrong size
  m = good();
  m.neighbours()[1].R_B_Bj()[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(from_message(m, spec, 7), InputError);  // NaN
  m = good();
  m.agent(3);
  EXPECT_THROW(from_message(m, spec, 7), InputError);  // someone else's sample
  m = good();
  m.neighbours()[1].neighbour(5);
  EXPECT_THROW(from_message(m, spec, 7), InputError);  // not a neighbour
  m = good();
  m.neighbours()[1].neighbour(1);
  EXPECT_THROW(from_message(m, spec, 7), InputError);  // twice
  m = good();
  m.compass_R_W_B(std::vector<double>(9, 0.0));
  EXPECT_THROW(from_message(m, spec, 7), InputError);  // the frameless law sees no world frame
  m = good();
  EXPECT_THROW(from_message(m, spec, 8), InputError);  // another run
  m.neighbours()[0].g_B({0.0, 0.0, 0.0});
  EXPECT_THROW(from_message(m, spec, 7), InputError);  // zero bearing
  try {
    m = good();
    m.neighbours()[0].g_B().push_back(1.0);
    from_message(m, spec, 7);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("neighbour 1 g_B has 4 numbers, expected 3"),
              std::string::npos)
        << e.what();
  }
}

TEST(DdsSamples, BadCommandIsRejected) {
  Twist twist;
  twist.v = Eigen::Vector3d(1, 2, 3);
  twist.w = Eigen::Vector3d(4, 5, 6);
  msg::Command m = to_message(2, 7, 3, 0, twist, 1e-6);
  EXPECT_EQ(twist_from_message(m, 3).w, twist.w);
  m.v_B().push_back(0.0);
  EXPECT_THROW(twist_from_message(m, 3), InputError);
  m = to_message(2, 7, 3, 0, twist, 1e-6);
  m.w_B()[2] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(twist_from_message(m, 3), InputError);
  m.w_B({1.0, 2.0});
  EXPECT_THROW(twist_from_message(m, 3), InputError);
}

TEST(DdsSamples, BadSpecIsRejected) {
  msg::FormationSpec m = to_message(two_neighbour_spec(), 3, 1, Mode::kLockstep);
  m.dimension(7);
  EXPECT_THROW(from_message(m, 0), InputError);
  m = to_message(two_neighbour_spec(), 3, 1, Mode::kLockstep);
  m.targets()[0].neighbour(0);
  EXPECT_THROW(from_message(m, 0), InputError);
  m = to_message(two_neighbour_spec(), 3, 1, Mode::kLockstep);
  m.gain_position(std::nan(""));
  EXPECT_THROW(from_message(m, 0), InputError);
  EXPECT_THROW(from_message(to_message(two_neighbour_spec(), 3, 1, Mode::kLockstep), 1),
               InputError);
}

// A real agent process' node against a fake world: bad samples are logged and counted, the
// good one is answered with exactly the command the core controller computes.
/// A star: agent 0 sees `leaves` others (a generic 2-D framework, not necessarily rigid).
std::string star_scenario(int leaves, int dimension) {
  std::string text = "name: star\nformation:\n  dimension: " + std::to_string(dimension) +
                     "\n  positions:\n";
  for (int i = 0; i <= leaves; ++i) {
    text += "    - [";
    for (int c = 0; c < dimension; ++c) {
      text += (c ? ", " : "") + std::to_string(c == 0 ? i : (i * (c + 3)) % 7 + 0.5 * c);
    }
    text += "]\n";
  }
  text += "  edges: [";
  for (int i = 1; i <= leaves; ++i) text += (i > 1 ? ", [0, " : "[0, ") + std::to_string(i) + "]";
  text += "]\ncontrol: {law: " + std::string(dimension == 3 ? "frameless" : "global") + "}\n";
  return text;
}

TEST(DdsSamples, ScenariosBeyondTheBoundedTopicsAreRefused) {
  // 64 neighbours fit the bounded sensing sample, 65 do not: refused naming the agent.
  EXPECT_NO_THROW(require_fits_topics(parse_scenario_text(star_scenario(64, 3), "star.yaml")));
  try {
    require_fits_topics(parse_scenario_text(star_scenario(65, 3), "star.yaml"));
    ADD_FAILURE() << "65 neighbours accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("formation.edges: agent 0 has 65 neighbours"),
              std::string::npos)
        << e.what();
  }
  // d = 8 fits (law 8 only), d = 9 does not.
  EXPECT_NO_THROW(require_fits_topics(parse_scenario_text(star_scenario(3, 8), "d8.yaml")));
  try {
    require_fits_topics(parse_scenario_text(star_scenario(3, 9), "d9.yaml"));
    ADD_FAILURE() << "d = 9 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("formation.dimension: 9"), std::string::npos)
        << e.what();
  }
}

TEST(DdsSamples, ParticipantIdsWhosePortsDoNotFitAreRefused) {
  // 7400 + 250 * 232 + 11 + 2 * 62 = 65535 is the last port there is.
  EXPECT_NO_THROW(require_ports_fit(232, 62));
  EXPECT_THROW(require_ports_fit(232, 63), InputError);
  EXPECT_NO_THROW(require_ports_fit(0, 20000));
  ParticipantOptions options;
  options.domain = 232;
  options.participant_id = 100;
  EXPECT_THROW(Participant participant(options), InputError);  // not Fast DDS's exit()
}

TEST(DdsSamples, ObserversTakeHighIdsNotARunsOnes) {
  // A monitor started before a run must not take id 0 (the world's) or 1..n (the agents').
  ParticipantOptions options;
  options.domain = kDomain;
  Participant first(options);
  Participant second(options);
  const int a = first.get()->get_qos().wire_protocol().participant_id;
  const int b = second.get()->get_qos().wire_protocol().participant_id;
  EXPECT_GE(a, kFirstObserverId);
  EXPECT_LE(a, kLastObserverId);
  EXPECT_GE(b, kFirstObserverId);
  EXPECT_LE(b, kLastObserverId);
  EXPECT_NE(a, b);  // the first one's ports are taken
}

TEST(DdsSamples, SensingAndCommandNeverGoByDataSharing) {
  // Their types would allow data sharing (bounded, unkeyed, preallocated writer memory: Fast
  // DDS 2.9, DataWriterImpl::check_datasharing_compatible), and Fast DDS's default AUTO would
  // take it; the profiles turn it OFF on both ends, since a data-sharing writer locks a
  // non-robust mutex of the reader's segment and a killed agent left the world's reader to
  // abort on it (deploy/profiles/topics.xml). OFF on one end would do; both are OFF so that
  // neither a world nor an agent of another profile file brings it back.
  msg::SensingPubSubType sensing;
  msg::CommandPubSubType command;
  EXPECT_TRUE(sensing.is_bounded());
  EXPECT_TRUE(command.is_bounded());
  EXPECT_FALSE(sensing.m_isGetKeyDefined);
  EXPECT_FALSE(command.m_isGetKeyDefined);
  for (TopicKind topic : {TopicKind::kSensing, TopicKind::kCommand}) {
    for (Mode mode : {Mode::kLockstep, Mode::kRealtime}) {
      const auto writer = writer_qos(topic, mode);
      EXPECT_EQ(writer.endpoint().history_memory_policy,
                eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE);
      EXPECT_EQ(writer.data_sharing().kind(), eprosima::fastdds::dds::OFF);
      EXPECT_EQ(reader_qos(topic, mode).data_sharing().kind(), eprosima::fastdds::dds::OFF);
    }
  }
}

TEST(DdsSamples, ProcessSchedulingNamesThePolicyOfTheCallingThread) {
  // What agents put in their status and the world in summary.json (`sextant run --scheduling`).
  std::string seen;
  std::thread probe([&] {
    sched_param none{};
    ASSERT_EQ(::sched_setscheduler(0, SCHED_BATCH, &none), 0);  // permitted to every user
    seen = app::process_scheduling();
    ASSERT_EQ(::sched_setscheduler(0, SCHED_OTHER, &none), 0);
    seen += "," + app::process_scheduling();
  });
  probe.join();
  EXPECT_EQ(seen, "batch,normal");
}

TEST(DdsAgentNode, RejectsBadSamplesAndAnswersGoodOnes) {
  agent::AgentOptions options;
  options.agent = 0;
  options.run = 5;
  options.participant.domain = kDomain;
  std::atomic<bool> stop{false};
  agent::AgentNode node(options);
  std::thread serving([&] { node.run(stop); });

  ParticipantOptions world_options;
  world_options.domain = kDomain;
  world_options.participant_id = kWorldParticipantId;
  Participant world(world_options);
  std::mutex mutex;
  std::vector<msg::Command> commands;
  bool ready = false;
  std::uint64_t reported_rejected = 0;
  TopicReader<msg::Command, msg::CommandPubSubType> command_reader(
      world, kCommandTopic, reader_qos(TopicKind::kCommand, Mode::kLockstep),
      [&](const msg::Command& c, const auto&) {
        std::lock_guard<std::mutex> lock(mutex);
        commands.push_back(c);
      });
  TopicReader<msg::AgentStatus, msg::AgentStatusPubSubType> status_reader(
      world, kStatusTopic, reader_qos(TopicKind::kStatus, Mode::kLockstep),
      [&](const msg::AgentStatus& s, const auto&) {
        std::lock_guard<std::mutex> lock(mutex);
        ready = ready || (s.state() == msg::AGENT_READY && s.run() == 5);
        if (s.state() == msg::AGENT_READY) reported_rejected = s.rejected();
      });
  TopicWriter<msg::Sensing, msg::SensingPubSubType> sensing(
      world, sensing_topic(0), writer_qos(TopicKind::kSensing, Mode::kLockstep));
  TopicWriter<msg::FormationSpec, msg::FormationSpecPubSubType> spec_writer(
      world, kFormationSpecTopic, writer_qos(TopicKind::kFormationSpec, Mode::kLockstep));
  ASSERT_TRUE(spec_writer.write(to_message(two_neighbour_spec(), 3, 5, Mode::kLockstep)));

  auto wait_for = [&](auto condition) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (condition()) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  };
  ASSERT_TRUE(wait_for([&] { return ready; })) << "the agent never became ready";

  const auto sent = measurements();
  msg::Sensing nan_sample = to_message(0, 5, 1, 0, 0.01, 3, sent, Eigen::MatrixXd());
  nan_sample.neighbours()[0].g_B()[1] = std::numeric_limits<double>::quiet_NaN();
  msg::Sensing short_sample = to_message(0, 5, 2, 0, 0.02, 3, sent, Eigen::MatrixXd());
  short_sample.neighbours()[1].R_B_Bj().resize(4);
  msg::Sensing foreign = to_message(0, 5, 3, 0, 0.03, 3, sent, Eigen::MatrixXd());
  foreign.agent(2);
  std::uint64_t written = 0;
  for (const msg::Sensing* bad : {&nan_sample, &short_sample, &foreign}) {
    ASSERT_TRUE(sensing.write(*bad));
    ++written;
    // KEEP_LAST 1: the next one only once the agent has rejected this one.
    ASSERT_TRUE(wait_for([&] { return node.counters().rejected == written; }))
        << "bad sample " << written << " was not rejected";
  }
  ASSERT_TRUE(sensing.write(to_message(0, 5, 4, 0, 0.04, 3, sent, Eigen::MatrixXd())));
  ASSERT_TRUE(wait_for([&] { return !commands.empty(); })) << "no command for the good sample";

  // A running agent republishes its counters on its status once a second.
  EXPECT_TRUE(wait_for([&] { return reported_rejected == 3; }))
      << "the agent's status never reported its 3 rejections (last: " << reported_rejected << ")";
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(commands.size(), 1u);
  EXPECT_EQ(commands[0].step(), 4);
  EXPECT_EQ(commands[0].run(), 5u);
  const Twist expected =
      AgentController(two_neighbour_spec()).command(sent, Eigen::MatrixXd());
  const Twist got = twist_from_message(commands[0], 3);
  EXPECT_EQ(got.v, expected.v);
  EXPECT_EQ(got.w, expected.w);
  EXPECT_EQ(node.counters().rejected, 3u);
  stop = true;
  serving.join();
}

TEST(DdsAgentNode, LeavesWhenTheWorldSaysTheRunIsOver) {
  // The world's spec again, marked finished, while its writers are all still matched: the
  // agent leaves (exit 0) at once instead of waiting to see the world go (WorldWatch).
  agent::AgentOptions options;
  options.agent = 0;
  options.run = 6;
  options.participant.domain = kDomain;
  std::atomic<bool> stop{false};
  std::atomic<int> code{-1};
  agent::AgentNode node(options);
  std::thread serving([&] { code = node.run(stop); });

  ParticipantOptions world_options;
  world_options.domain = kDomain;
  world_options.participant_id = kWorldParticipantId;
  Participant world(world_options);
  TopicReader<msg::Command, msg::CommandPubSubType> command_reader(
      world, kCommandTopic, reader_qos(TopicKind::kCommand, Mode::kRealtime),
      [](const msg::Command&, const auto&) {});
  std::atomic<bool> ready{false};
  TopicReader<msg::AgentStatus, msg::AgentStatusPubSubType> status_reader(
      world, kStatusTopic, reader_qos(TopicKind::kStatus, Mode::kRealtime),
      [&](const msg::AgentStatus& s, const auto&) {
        if (s.state() == msg::AGENT_READY && s.run() == 6) ready = true;
      });
  TopicWriter<msg::Sensing, msg::SensingPubSubType> sensing(
      world, sensing_topic(0), writer_qos(TopicKind::kSensing, Mode::kRealtime));
  TopicWriter<msg::FormationSpec, msg::FormationSpecPubSubType> spec_writer(
      world, kFormationSpecTopic, writer_qos(TopicKind::kFormationSpec, Mode::kRealtime));
  msg::FormationSpec spec = to_message(two_neighbour_spec(), 3, 6, Mode::kRealtime);
  ASSERT_TRUE(spec_writer.write(spec));
  auto wait_for = [](auto condition) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!condition() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return condition();
  };
  // Serving the unfinished spec: subscribed to its sensing and ready for the run.
  ASSERT_TRUE(wait_for([&] { return sensing.matched() > 0 && ready; }))
      << "the agent never became ready (sensing matched " << sensing.matched() << ")";
  EXPECT_EQ(code.load(), -1) << "the agent left before the run was over";
  spec.finished(true);
  ASSERT_TRUE(spec_writer.write(spec));
  // With the world's writers matched all along (checked below), only the goodbye lets it go.
  EXPECT_TRUE(wait_for([&] { return code.load() != -1; }))
      << "the agent did not leave when the run was over";
  EXPECT_EQ(code.load(), 0);
  EXPECT_EQ(sensing.matched(), 1) << "the world's writer went: the test proves nothing";
  stop = true;
  serving.join();
}

}  // namespace
}  // namespace sextant::dds
