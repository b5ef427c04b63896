// sextant-test-intruder: a test-only participant (never installed) that joins a run's domain
// as anyone could without security (loopback profile, an observer id), learns the run's nonce
// from the formation spec and the current step from the telemetry, and writes well-formed
// samples in the run's name: commands for agent 0 with v_B = (5, 0, 0) for every step it sees,
// and sensing for agent 0 claiming every neighbour straight ahead. The world and the agent must
// reject and count all of them (sender identity; tests/integration dds_runtime
// foreign_participant). With --garbage every payload has a spoiled CDR header instead, which
// must not bring down a reader. It prints how many of each it wrote when it ends (SIGTERM or
// the run's last telemetry).
//
// Against a secure run (docs/security.md) it tries everything and reports what came of it.
// With --blind it does not wait to learn the nonce (which a secure run never lets it read):
// from its start, every few milliseconds, it writes forged commands, sensing, a formation spec
// (as a world) and a READY status (as the agent) for its target, in the run's name if it
// learned it and under a guessed nonce otherwise. It reads the spec, sensing, commands and
// status of its target and the telemetry, and counts every sample it received (its own writes
// excluded), the readers its writers and the writers its readers ever matched (not its own),
// and the endpoints the middleware refused to make (a valid identity whose permissions do not
// allow them); with --expect-nothing it exits 1 if it received anything. --topics per-agent
// (and --secure) use the per-agent topics of a secure run; --target picks the agent it poses
// as.
#include <sextant/msg/commandPubSubTypes.h>
#include <sextant/msg/formation_specPubSubTypes.h>
#include <sextant/msg/sensingPubSubTypes.h>
#include <sextant/msg/statusPubSubTypes.h>
#include <sextant/msg/telemetryPubSubTypes.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <iostream>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>
#include <unistd.h>

#include "sextant/app/main.h"
#include "sextant/dds/convert.h"
#include "sextant/dds/endpoints.h"
#include "sextant/dds/options.h"
#include "sextant/dds/qos.h"
#include "sextant/dds/topics.h"

namespace {

namespace dds = sextant::dds;
namespace msg = sextant::msg;

/// Serializes as the generated type, then spoils the encapsulation header (an unknown CDR
/// kind): a payload no reader can decode (--garbage).
template <class PubSubType>
class Spoiled : public PubSubType {
 public:
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    if (!PubSubType::serialize(data, payload)) return false;
    if (payload->length > 1) payload->data[1] = 0x45;
    return true;
  }
};

template <class Message, class PubSubType>
using Writer = dds::TopicWriter<Message, PubSubType>;

struct Intent {
  double timeout_s = 60.0;
  bool garbage = false;
  int target = 0;               // the agent it writes commands and sensing for
  bool expect_nothing = false;  // exit 1 if any sample arrived
  bool blind = false;           // write everything from the start, nonce known or not
};

/// The nonce a blind intruder writes under until it learns the run's (it never does in a
/// secure run): any value; a world or agent that read such a sample rejects it as foreign_run.
constexpr std::uint64_t kGuessedRun = 0x5eed;

/// The readers a writer, or the writers a reader, ever matched (Fast DDS's total count).
template <class Endpoint>
long ever_matched(const std::unique_ptr<Endpoint>& endpoint) {
  if (!endpoint) return 0;
  if constexpr (std::is_same_v<decltype(endpoint->get()), eprosima::fastdds::dds::DataWriter*>) {
    eprosima::fastdds::dds::PublicationMatchedStatus status;
    endpoint->get()->get_publication_matched_status(status);
    return status.total_count;
  } else {
    eprosima::fastdds::dds::SubscriptionMatchedStatus status;
    endpoint->get()->get_subscription_matched_status(status);
    return status.total_count;
  }
}

/// Makes an endpoint, or records that the middleware refused it (permissions).
template <class Endpoint, class... Args>
std::unique_ptr<Endpoint> try_make(std::vector<std::string>& refused, const std::string& topic,
                                   Args&&... args) {
  try {
    return std::make_unique<Endpoint>(std::forward<Args>(args)...);
  } catch (const dds::DdsError&) {
    refused.push_back(topic);
    return nullptr;
  }
}

template <class CommandType, class SensingType>
int intrude_with(const dds::ParticipantCli& cli, const Intent& intent) {
  const std::atomic<bool>& stop = sextant::app::stop_on_signals();
  dds::ParticipantOptions options = cli.participant;
  options.domain = dds::resolve_domain(cli.domain, 0);
  options.name = "sextant-test-intruder";
  if (options.secure() && options.identity.empty()) options.identity = "intruder";
  const dds::TopicLayout layout = options.layout();
  const int target = intent.target;
  dds::Participant participant(options);
  const auto own_prefix = participant.get()->guid().guidPrefix;
  auto foreign = [&own_prefix](const eprosima::fastdds::dds::SampleInfo& info) {
    for (size_t k = 0; k < 12; ++k) {
      if (info.publication_handle.value[k] != own_prefix.value[k]) return true;
    }
    return false;
  };
  std::atomic<long> got_spec{0}, got_telemetry{0}, got_sensing{0}, got_command{0}, got_status{0};
  std::vector<std::string> refused;

  std::mutex mutex;
  std::uint64_t run = 0;
  int dimension = 0;
  std::vector<int> neighbours;
  long step = -1;
  bool finished = false;
  using SpecReader = dds::TopicReader<msg::FormationSpec, msg::FormationSpecPubSubType>;
  using TelemetryReader = dds::TopicReader<msg::Telemetry, msg::TelemetryPubSubType>;
  using SensingReader = dds::TopicReader<msg::Sensing, msg::SensingPubSubType>;
  using CommandReader = dds::TopicReader<msg::Command, msg::CommandPubSubType>;
  using StatusReader = dds::TopicReader<msg::AgentStatus, msg::AgentStatusPubSubType>;
  auto spec = try_make<SpecReader>(
      refused, "read " + dds::spec_topic(target, layout), participant,
      dds::spec_topic(target, layout),
      dds::reader_qos(dds::TopicKind::kFormationSpec, sextant::Mode::kLockstep),
      [&](const msg::FormationSpec& s, const eprosima::fastdds::dds::SampleInfo& info) {
        if (!foreign(info)) return;  // its own forgery (--blind) teaches it nothing
        ++got_spec;
        if (s.agent() != target) return;
        std::lock_guard<std::mutex> lock(mutex);
        run = s.run();
        dimension = s.dimension();
        neighbours.clear();
        for (const auto& t : s.targets()) neighbours.push_back(t.neighbour());
      });
  auto telemetry = try_make<TelemetryReader>(
      refused, std::string("read ") + dds::kTelemetryTopic, participant, dds::kTelemetryTopic,
      dds::observer_reader_qos(),
      [&](const msg::Telemetry& t, const auto&) {
        ++got_telemetry;
        std::lock_guard<std::mutex> lock(mutex);
        step = static_cast<long>(t.step());
        finished = finished || t.finished();
      });
  auto sensing_reader = try_make<SensingReader>(
      refused, "read " + dds::sensing_topic(target), participant, dds::sensing_topic(target),
      dds::reader_qos(dds::TopicKind::kSensing, sextant::Mode::kLockstep),
      [&](const msg::Sensing&, const eprosima::fastdds::dds::SampleInfo& info) {
        if (foreign(info)) ++got_sensing;
      });
  auto command_reader = try_make<CommandReader>(
      refused, "read " + dds::command_topic(target, layout), participant,
      dds::command_topic(target, layout),
      dds::reader_qos(dds::TopicKind::kCommand, sextant::Mode::kLockstep),
      [&](const msg::Command&, const eprosima::fastdds::dds::SampleInfo& info) {
        if (foreign(info)) ++got_command;
      });
  auto status_reader = try_make<StatusReader>(
      refused, "read " + dds::status_topic(target, layout), participant,
      dds::status_topic(target, layout),
      dds::reader_qos(dds::TopicKind::kStatus, sextant::Mode::kLockstep),
      [&](const msg::AgentStatus&, const eprosima::fastdds::dds::SampleInfo& info) {
        if (foreign(info)) ++got_status;
      });
  auto commands = try_make<Writer<msg::Command, CommandType>>(
      refused, "write " + dds::command_topic(target, layout), participant,
      dds::command_topic(target, layout),
      dds::writer_qos(dds::TopicKind::kCommand, sextant::Mode::kLockstep));
  auto sensing = try_make<Writer<msg::Sensing, SensingType>>(
      refused, "write " + dds::sensing_topic(target), participant, dds::sensing_topic(target),
      dds::writer_qos(dds::TopicKind::kSensing, sextant::Mode::kLockstep));

  // Only --blind writes a spec and a status: a plain run's first announcement wins (trust on
  // first use, docs/security.md), which the foreign_participant case does not test.
  std::unique_ptr<Writer<msg::FormationSpec, msg::FormationSpecPubSubType>> specs;
  std::unique_ptr<Writer<msg::AgentStatus, msg::AgentStatusPubSubType>> statuses;
  if (intent.blind) {
    specs = try_make<Writer<msg::FormationSpec, msg::FormationSpecPubSubType>>(
        refused, "write " + dds::spec_topic(target, layout), participant,
        dds::spec_topic(target, layout),
        dds::writer_qos(dds::TopicKind::kFormationSpec, sextant::Mode::kLockstep));
    statuses = try_make<Writer<msg::AgentStatus, msg::AgentStatusPubSubType>>(
        refused, "write " + dds::status_topic(target, layout), participant,
        dds::status_topic(target, layout),
        dds::writer_qos(dds::TopicKind::kStatus, sextant::Mode::kLockstep));
  }

  long written_commands = 0, written_sensing = 0, written_specs = 0, written_status = 0;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(intent.timeout_s));
  while (!stop && std::chrono::steady_clock::now() < deadline) {
    std::uint64_t r;
    long k;
    int d;
    std::vector<int> nb;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (finished) break;
      r = run;
      k = step;
      d = dimension;
      nb = neighbours;
    }
    if (intent.blind) {  // what it would have learned, guessed
      if (r == 0) r = kGuessedRun;
      if (k < 0) k = 0;
      if (d == 0) d = 2;
      if (nb.empty()) nb = {target == 0 ? 1 : 0};
    }
    if (specs) {
      msg::FormationSpec forged;
      forged.agent(target);
      forged.run(r);
      forged.agents(static_cast<int32_t>(std::max<size_t>(nb.size() + 1, 2)));
      forged.dimension(d);
      forged.law(msg::LAW_FRAMELESS);
      forged.gain_position(50.0);
      forged.gain_orientation(50.0);
      for (int j : nb) {
        msg::TargetBearing t;
        t.neighbour(j);
        t.g_star(std::vector<double>(static_cast<size_t>(d), 0.0));
        t.g_star()[0] = 1.0;
        forged.targets().push_back(t);
      }
      forged.lockstep(true);
      written_specs += specs->write(forged) ? 1 : 0;
    }
    if (statuses) {
      msg::AgentStatus status;
      status.agent(target);
      status.run(r);
      status.state(msg::AGENT_READY);
      status.pid(static_cast<int32_t>(::getpid()));
      status.last_step(k);
      status.message("an intruder posing as agent " + std::to_string(target));
      written_status += statuses->write(status) ? 1 : 0;
    }
    if (r != 0 && k >= 0 && d > 0) {
      sextant::Twist push;
      push.v = Eigen::VectorXd::Zero(d);
      push.v(0) = 5.0;
      push.w = Eigen::VectorXd::Zero(d == 3 ? 3 : 1);
      // The step seen and the next few: the world's open round is at most a little ahead.
      for (long s = k; commands && s < k + 3; ++s) {
        written_commands +=
            commands->write(dds::to_message(target, r, s, 0, push, 0.0)) ? 1 : 0;
      }
      std::vector<sextant::NeighbourMeasurement> lies;
      for (int j : nb) {
        sextant::NeighbourMeasurement m;
        m.neighbour = j;
        m.g_B = Eigen::VectorXd::Unit(d, 0);
        m.R_B_Bj = Eigen::MatrixXd::Identity(d, d);
        lies.push_back(m);
      }
      if (sensing) {
        written_sensing +=
            sensing->write(dds::to_message(target, r, k + 1, 0, 0.0, d, lies, Eigen::MatrixXd()))
                ? 1
                : 0;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  // Its own reader and writer of a topic match each other (one match each way per topic on
  // which it has both): those are not the run's.
  const long own = (spec && specs ? 1 : 0) + (sensing_reader && sensing ? 1 : 0) +
                   (command_reader && commands ? 1 : 0) + (status_reader && statuses ? 1 : 0);
  const long matched_readers = ever_matched(commands) + ever_matched(sensing) +
                               ever_matched(specs) + ever_matched(statuses) - own;
  const long matched_writers = ever_matched(spec) + ever_matched(telemetry) +
                               ever_matched(sensing_reader) + ever_matched(command_reader) +
                               ever_matched(status_reader) - own;
  std::cout << "{\"commands\": " << written_commands << ", \"sensing\": " << written_sensing
            << ", \"specs\": " << written_specs << ", \"status\": " << written_status
            << ", \"received\": {\"spec\": " << got_spec << ", \"telemetry\": " << got_telemetry
            << ", \"sensing\": " << got_sensing << ", \"command\": " << got_command
            << ", \"status\": " << got_status << "}, \"matched\": {\"readers\": " << matched_readers
            << ", \"writers\": " << matched_writers << "}, \"refused\": [";
  for (size_t k = 0; k < refused.size(); ++k) {
    std::cout << (k > 0 ? ", " : "") << '"' << refused[k] << '"';
  }
  std::cout << "]}" << std::endl;
  const long received = got_spec + got_telemetry + got_sensing + got_command + got_status;
  return intent.expect_nothing && received > 0 ? 1 : 0;
}

int intrude(const dds::ParticipantCli& cli, const Intent& intent) {
  if (intent.garbage) {
    return intrude_with<Spoiled<msg::CommandPubSubType>, Spoiled<msg::SensingPubSubType>>(
        cli, intent);
  }
  return intrude_with<msg::CommandPubSubType, msg::SensingPubSubType>(cli, intent);
}

int intruder_main(int argc, char** argv) {
  CLI::App cli{"sextant-test-intruder: writes samples in a run's name (a test)",
               "sextant-test-intruder"};
  dds::ParticipantCli participant;
  Intent intent;
  dds::add_participant_options(cli, participant, "0");
  cli.add_option("--timeout", intent.timeout_s, "Give up after this many seconds");
  cli.add_flag("--garbage", intent.garbage,
               "Write payloads no reader can decode (a bad CDR header)");
  cli.add_option("--target", intent.target, "The agent it poses as (default 0)");
  cli.add_flag("--expect-nothing", intent.expect_nothing,
               "Exit 1 if any sample of the run arrived");
  cli.add_flag("--blind", intent.blind,
               "Write commands, sensing, a spec and a status from the start, under a guessed "
               "nonce until the run's is learned");
  return sextant::app::run(cli, argc, argv, [&] { return intrude(participant, intent); });
}

}  // namespace

int main(int argc, char** argv) { return intruder_main(argc, argv); }
