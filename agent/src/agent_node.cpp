#include "sextant/agent/agent_node.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <thread>

#include "sextant/app/log.h"
#include "sextant/geometry/geometry.h"
#include "sextant/app/process.h"
#include "sextant/base/error.h"
#include "sextant/dds/convert.h"
#include "sextant/dds/qos.h"
#include "sextant/dds/security.h"
#include "sextant/dds/topics.h"

namespace sextant::agent {

namespace {

/// An agent's counters go out on its status this often.
constexpr std::chrono::seconds kStatusPeriod{1};
/// The main loop looks at its matches, its lease and stop at least this often.
constexpr std::chrono::milliseconds kMainLoopPoll{100};

/// Throws std::invalid_argument unless `twist` has the shape the world accepts for `spec`.
void require_twist_shape(const Twist& twist, const AgentSpec& spec) {
  const long d = spec.dimension;
  const long w = twist.w.size();
  if (twist.v.size() != d || (w != 0 && w != twist_dimension(spec.dimension))) {
    throw std::invalid_argument("a twist needs v of size " + std::to_string(d) +
                                " and w of size 0 or " +
                                std::to_string(twist_dimension(spec.dimension)) + ", got " +
                                std::to_string(twist.v.size()) + " and " + std::to_string(w));
  }
  if (!twist.v.allFinite() || !twist.w.allFinite()) {
    throw std::invalid_argument("the twist is not finite");
  }
}

/// The participant of a writer: its GUID prefix, the first 12 bytes of its instance handle.
AgentNode::ParticipantId participant_of(const eprosima::fastrtps::rtps::InstanceHandle_t& writer) {
  AgentNode::ParticipantId id{};
  for (size_t k = 0; k < id.size(); ++k) id[k] = writer.value[k];
  return id;
}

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

}  // namespace

AgentNode::AgentNode(const AgentOptions& options)
    : options_(options),
      participant_(participant_options(options)),
      run_(options.run),
      scheduling_(app::process_scheduling()),
      world_watch_(options.world_lost_timeout_s) {
  spdlog::info("agent {}: scheduling {}", options_.agent, scheduling_);
  // It hears only of participants coming and going (through the participant's JoinWatch).
  participant_.set_listener(&participant_listener_);
  status_writer_ = std::make_unique<StatusWriter>(
      participant_, dds::status_topic(options_.agent, options_.participant.layout()),
      dds::writer_qos(dds::TopicKind::kStatus, Mode::kLockstep));
  publish_status(msg::AGENT_STARTING, "waiting for the formation spec");
  spec_reader_ = std::make_unique<SpecReader>(
      participant_, dds::spec_topic(options_.agent, options_.participant.layout()),
      dds::reader_qos(dds::TopicKind::kFormationSpec, Mode::kLockstep),
      [this](const msg::FormationSpec& sample, const eprosima::fastdds::dds::SampleInfo& info) {
        on_spec(sample, participant_of(info.publication_handle));
      });
}

AgentNode::~AgentNode() {
  participant_.set_listener(nullptr);  // it is destroyed before the participant
  publish_status(msg::AGENT_STOPPING, "leaving");
  // Endpoints first (the sensing callback uses the controller), then the participant.
  sensing_reader_.reset();
  command_writer_.reset();
  spec_reader_.reset();
  status_writer_.reset();
}

AgentCounters AgentNode::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

void AgentNode::reject(const std::string& what) {
  std::uint64_t rejected = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    rejected = ++counters_.rejected;
  }
  // Logged at a bounded rate, counted, never fatal: a bad sample must not stop a formation.
  if (app::worth_logging(rejected)) {
    spdlog::error("agent {}: rejected {} (rejected so far: {})", options_.agent, what, rejected);
  }
}

void AgentNode::on_spec(const msg::FormationSpec& sample, const ParticipantId& sender) {
  if (sample.agent() != options_.agent) return;  // the other agents' specs share the topic
  try {
    dds::SpecSample spec = dds::from_message(sample, options_.agent);
    std::lock_guard<std::mutex> lock(mutex_);
    if (options_.run != 0 && spec.run != options_.run) {
      throw InputError("formation_spec sample of run " + std::to_string(spec.run) +
                       ", this agent serves run " + std::to_string(options_.run));
    }
    // The first spec of a run names the run's world; the run's spec from anyone else is not
    // the world's (a new run, from a new world, is taken when no run was asked for).
    const bool same_run = world_ && spec.run == run_;
    if (same_run && sender != *world_) {
      throw InputError("formation_spec sample of run " + std::to_string(spec.run) +
                       " from a participant that is not the run's world");
    }
    if (same_run) {
      // The world's spec again (durable): nothing new, unless the run is over.
      if (spec.finished) {
        world_watch_.said_goodbye();
        wake_.notify_all();
      }
      return;
    }
    if (spec.finished) return;  // the end of a run this agent never served
    pending_spec_ = std::move(spec);
    pending_world_ = sender;
    wake_.notify_all();
  } catch (const InputError& e) {
    reject(e.what());
  }
}

void AgentNode::start_control() {
  dds::SpecSample spec;
  ParticipantId world{};
  {
    std::lock_guard<std::mutex> lock(mutex_);
    spec = std::move(*pending_spec_);
    world = pending_world_;
    pending_spec_.reset();
  }
  // A new spec (a new run of the world) replaces the endpoints: the mode sets their QoS.
  sensing_reader_.reset();
  command_writer_.reset();
  {
    const ControllerFactory& make =
        options_.controllers ? options_.controllers : ControllerFactory(paper_controller);
    std::unique_ptr<Controller> controller = make(spec.spec);
    if (!controller) throw std::runtime_error("the controller factory made no controller");
    std::lock_guard<std::mutex> lock(mutex_);
    controller_ = std::move(controller);
    spec_ = spec.spec;
    run_ = spec.run;
    world_ = world;
    world_watch_.reset();
  }
  // Announce the run's agent before any command of it: the world takes agent i's commands only
  // from the participant whose status speaks for agent i in this run.
  publish_status(msg::AGENT_STARTING, "spec received");
  command_writer_ = std::make_unique<CommandWriter>(
      participant_, dds::command_topic(options_.agent, options_.participant.layout()),
      dds::writer_qos(dds::TopicKind::kCommand, spec.mode));
  sensing_reader_ = std::make_unique<SensingReader>(
      participant_, dds::sensing_topic(options_.agent),
      dds::reader_qos(dds::TopicKind::kSensing, spec.mode),
      [this](const msg::Sensing& sample, const eprosima::fastdds::dds::SampleInfo& info) {
        on_sensing(sample, participant_of(info.publication_handle));
      },
      nullptr,
      [this](int current) {
        std::lock_guard<std::mutex> lock(mutex_);
        world_watch_.matched(current, std::chrono::steady_clock::now());
        wake_.notify_all();
      });
  spdlog::info("agent {}: spec of run {} received: {} law, {} neighbours, {} mode",
               options_.agent, spec.run, law_name(spec.spec.law), spec.spec.targets.size(),
               mode_name(spec.mode));
}

void AgentNode::ParticipantListener::on_participant_discovery(
    eprosima::fastdds::dds::DomainParticipant*,
    eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) {
  using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
  if (info.status != Status::DROPPED_PARTICIPANT && info.status != Status::REMOVED_PARTICIPANT) {
    return;
  }
  ParticipantId id{};
  for (size_t k = 0; k < id.size(); ++k) id[k] = info.info.m_guid.guidPrefix.value[k];
  std::lock_guard<std::mutex> lock(node_.mutex_);
  if (!node_.world_ || id != *node_.world_) return;
  node_.on_world_participant(info.status == Status::DROPPED_PARTICIPANT);
}

void AgentNode::on_world_participant(bool dropped) {
  // Under mutex_. Fast DDS unmatches the participant's writers first, then tells of it.
  if (dropped) {
    world_watch_.participant_dropped(std::chrono::steady_clock::now());
  } else {
    world_watch_.said_goodbye();
  }
  wake_.notify_all();
}

void AgentNode::on_sensing(const msg::Sensing& sample, const ParticipantId& sender) {
  const auto received = std::chrono::steady_clock::now();
  // Samples arrive one at a time on the receive thread: one command buffer, reused.
  msg::Command& command = command_;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!controller_) return;
    if (!world_ || sender != *world_) {
      lock.unlock();
      reject("sensing sample from a participant that is not the world of run " +
             std::to_string(run_));
      return;
    }
    SensingRound round;
    try {
      round = dds::from_message(sample, spec_, run_);
    } catch (const InputError& e) {
      lock.unlock();
      reject(e.what());
      return;
    }
    if (options_.sensing_filter && !options_.sensing_filter(round)) return;
    // The paper's laws are the core function `sim` calls, on the same doubles (world.h).
    Twist twist;
    try {
      twist = controller_->command(round);
      require_twist_shape(twist, spec_);
    } catch (const std::exception& e) {
      // A broken law ends the program (exit 1) from its main thread, never from here.
      failure_ = std::string("the controller failed at step ") + std::to_string(round.step) +
                 ": " + e.what();
      wake_.notify_all();
      return;
    }
    const double compute_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - received).count();
    dds::fill_message(command, options_.agent, run_, round.step, round.stage, twist, compute_s);
    counters_.last_step = round.step;
    ++counters_.commands;
  }
  if (!command_writer_->write(command)) {
    spdlog::warn("agent {}: command for step {} not written", options_.agent, command.step());
  }
}

std::uint64_t AgentNode::publish_status(msg::AgentState state, const std::string& message) {
  if (!status_writer_) return 0;
  msg::AgentStatus status;
  status.agent(options_.agent);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    status.run(run_);
    status.last_step(counters_.last_step);
    status.commands(counters_.commands);
    status.rejected(counters_.rejected);
  }
  status.state(state);
  status.pid(static_cast<int32_t>(::getpid()));
  status.message(message);
  status.scheduling(scheduling_);
  status_writer_->write(status);
  return status.rejected();
}

int AgentNode::run(const std::atomic<bool>& stop) {
  bool ready = false;
  bool cut_off = false;
  auto asserted = std::chrono::steady_clock::now();
  auto reported = asserted;
  std::uint64_t reported_rejected = 0;  // counters_.rejected in the last status written
  auto rejected_since = [this](std::uint64_t seen) {
    std::lock_guard<std::mutex> lock(mutex_);
    return counters_.rejected != seen;
  };
  while (!stop) {
    const auto now = std::chrono::steady_clock::now();
    if (now - asserted > std::chrono::duration<double>(dds::kAgentLeaseSeconds / 4.0)) {
      status_writer_->get()->assert_liveliness();
      asserted = now;
    }
    bool have_spec = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      have_spec = pending_spec_.has_value();
    }
    if (have_spec) {
      start_control();
      ready = false;
    }
    // Ready once both directions to the world are matched: from then on no sample is lost
    // to discovery (the world starts the clock only when every agent is ready).
    if (!ready && sensing_reader_ && sensing_reader_->matched() > 0 &&
        command_writer_->matched() > 0) {
      ready = true;
      reported_rejected = publish_status(msg::AGENT_READY, "ready");
      reported = now;
    } else if (ready && (now - reported > kStatusPeriod || rejected_since(reported_rejected))) {
      // The counters (commands, rejected) once a second, and a rejection at the next poll: the
      // world's summary of a short run must not miss what this agent refused.
      reported_rejected = publish_status(msg::AGENT_READY, "ready");
      reported = now;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!failure_.empty()) {
        spdlog::error("agent {}: {}", options_.agent, failure_);
        return 1;
      }
    }
    WorldWatch::Verdict verdict = WorldWatch::Verdict::kServe;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      verdict = world_watch_.verdict(now);
      if (world_watch_.cut_off() != cut_off) {
        cut_off = world_watch_.cut_off();
        if (cut_off) {
          spdlog::warn(
              "agent {}: the world's participant lease expired (cut off, or gone); "
              "waiting up to {} s for it to come back",
              options_.agent, options_.world_lost_timeout_s);
        } else {
          spdlog::info("agent {}: the world is back", options_.agent);
        }
      }
    }
    if (options_.exit_with_world && verdict == WorldWatch::Verdict::kLeft) {
      spdlog::info("agent {}: the world left; stopping", options_.agent);
      return 0;
    }
    if (options_.exit_with_world && verdict == WorldWatch::Verdict::kLostForGood) {
      spdlog::error("agent {}: no contact with the world for {} s; stopping", options_.agent,
                    options_.world_lost_timeout_s);
      return 1;
    }
    // Woken by a spec, a failure or a change of the world's matching; otherwise every
    // kMainLoopPoll (liveliness every lease / 4, the command writer's matching, stop, the
    // world's goodbye grace): ten wake-ups a second, not a busy loop beside the control path
    // (at 50 a second, 256 agents waiting to start took a core between them).
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait_for(lock, kMainLoopPoll, [&] {
      return pending_spec_.has_value() || stop.load() || !failure_.empty() ||
             world_watch_.verdict(std::chrono::steady_clock::now()) != WorldWatch::Verdict::kServe;
    });
  }
  return 0;
}

}  // namespace sextant::agent
