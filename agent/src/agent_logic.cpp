#include "agent_logic.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>

#include "sextant/app/log.h"
#include "sextant/app/process.h"
#include "sextant/base/error.h"
#include "sextant/geometry/geometry.h"

namespace sextant::agent {

namespace {

/// An agent's counters go out on its status this often.
constexpr std::chrono::seconds kStatusPeriod{1};
/// The main loop looks at its matches, its lease and stop at least this often.
constexpr std::chrono::milliseconds kMainLoopPoll{100};

}  // namespace

void require_twist_shape(const Twist& twist, const AgentSpec& spec) {
  const long d = spec.dimension;
  const long w = twist.w.size();
  if (twist.v.size() != d || (w != 0 && w != twist_dimension(spec.dimension))) {
    throw InputError("a twist needs v of size " + std::to_string(d) + " and w of size 0 or " +
                     std::to_string(twist_dimension(spec.dimension)) + ", got " +
                     std::to_string(twist.v.size()) + " and " + std::to_string(w));
  }
  if (!twist.v.allFinite() || !twist.w.allFinite()) {
    throw InputError("the twist is not finite");
  }
}

AgentLogic::AgentLogic(const AgentLogicOptions& options, AgentTransport& transport)
    : options_(options),
      transport_(transport),
      scheduling_(app::process_scheduling()),
      pid_(static_cast<long>(::getpid())),
      run_(options.run),
      world_watch_(options.world_lost_timeout_s) {
  spdlog::info("agent {}: scheduling {}", options_.agent, scheduling_);
  publish_status(AgentState::kStarting, "waiting for the formation spec");
}

void AgentLogic::leave() {
  publish_status(AgentState::kStopping, "leaving");
  close_control();  // the sensing callback uses the controller: endpoints first
}

AgentCounters AgentLogic::counters() const {
  AgentCounters counters;
  counters.commands = commands_.load(std::memory_order_relaxed);
  counters.last_step = last_step_.load(std::memory_order_relaxed);
  std::lock_guard<std::mutex> lock(mutex_);
  counters.rejected = rejected_;
  return counters;
}

void AgentLogic::on_rejected(const std::string& what) {
  std::uint64_t rejected = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    rejected = ++rejected_;
  }
  // Logged at a bounded rate, counted, never fatal: a bad sample must not stop a formation.
  if (app::worth_logging(rejected)) {
    spdlog::error("agent {}: rejected {} (rejected so far: {})", options_.agent, what, rejected);
  }
}

void AgentLogic::on_spec(const SpecReceived& spec, const ParticipantId& sender) {
  try {
    std::lock_guard<std::mutex> lock(mutex_);
    if (spec.spec.agent != options_.agent) {
      throw InputError("formation_spec sample for agent " + std::to_string(spec.spec.agent) +
                       ": expected agent " + std::to_string(options_.agent));
    }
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
    pending_spec_ = spec;
    pending_world_ = sender;
    wake_.notify_all();
  } catch (const InputError& e) {
    on_rejected(e.what());
  }
}

void AgentLogic::start_control() {
  SpecReceived spec;
  ParticipantId world{};
  {
    std::lock_guard<std::mutex> lock(mutex_);
    spec = std::move(*pending_spec_);
    world = pending_world_;
    pending_spec_.reset();
  }
  // The control endpoints opened at the start serve the first run: their QoS is the same in
  // both modes (sextant/dds/qos.h), and keeping them spares the second round of discovery (and
  // of crypto tokens under --secure) that recreating them cost. A later run (a new world)
  // replaces them: the run's state is written only while no sensing callback can read it.
  const bool later_run = armed_.load(std::memory_order_relaxed);
  if (later_run) close_control();
  {
    const ControllerFactory& make =
        options_.controllers ? options_.controllers : ControllerFactory(paper_controller);
    std::unique_ptr<Controller> controller = make(spec.spec);
    if (!controller) {
      throw InputError("agent " + std::to_string(options_.agent) +
                       ": the controller factory made no controller for the spec of run " +
                       std::to_string(spec.run));
    }
    std::lock_guard<std::mutex> lock(mutex_);
    controller_ = std::move(controller);
    spec_ = spec.spec;
    run_ = spec.run;
    world_ = world;
    world_watch_.reset();
    // The world's writers may have matched before its spec arrived (the endpoints open at the
    // start): the watch begins with what is matched now.
    const auto now = std::chrono::steady_clock::now();
    if (sensing_matched_ > 0) world_watch_.matched(sensing_matched_, now);
  }
  armed_.store(true, std::memory_order_release);  // on_sensing reads the run from now on
  // Announce the run's agent before any command of it: the world takes agent i's commands only
  // from the participant whose status speaks for agent i in this run (and it sends sensing only
  // once every agent said READY, after this).
  publish_status(AgentState::kStarting, "spec received");
  if (!control_open_) open_control(spec.mode);
  spdlog::info("agent {}: spec of run {} received: {} law, {} neighbours, {} mode",
               options_.agent, spec.run, law_name(spec.spec.law), spec.spec.targets.size(),
               mode_name(spec.mode));
}

void AgentLogic::open_control(Mode mode) {
  transport_.open_control(mode);
  control_open_ = true;
}

void AgentLogic::close_control() {
  transport_.close_control();  // no sensing callback runs after it returned
  control_open_ = false;
  std::lock_guard<std::mutex> lock(mutex_);
  sensing_matched_ = 0;
}

void AgentLogic::on_sensing_matched(int current) {
  std::lock_guard<std::mutex> lock(mutex_);
  sensing_matched_ = current;
  // Before its spec no world is served: a writer matched and gone then is no world leaving.
  if (!world_) return;
  world_watch_.matched(current, std::chrono::steady_clock::now());
  wake_.notify_all();
}

void AgentLogic::on_participant_gone(const ParticipantId& participant, bool dropped) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!world_ || participant != *world_) return;
  // The transport unmatches the participant's writers first, then tells of it.
  if (dropped) {
    world_watch_.participant_dropped(std::chrono::steady_clock::now());
  } else {
    world_watch_.said_goodbye();
  }
  wake_.notify_all();
}

void AgentLogic::on_spec_liveliness(const ParticipantId& participant, bool alive) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!world_ || participant != *world_) return;
  if (alive) {
    world_watch_.world_heard();
  } else {
    world_watch_.world_silent(std::chrono::steady_clock::now());
  }
  wake_.notify_all();
}

void AgentLogic::on_sensing(const ReceivedSensing& sample, const ParticipantId& sender) {
  // The per-sample path: no lock (the run's state is not written while sensing can arrive,
  // agent_logic.h) and no allocation once the round and the answer have their shape (the
  // decode and the law reuse round_, twist_ and the law's workspace; agent_allocations_test).
  const auto received = std::chrono::steady_clock::now();
  if (!armed_.load(std::memory_order_acquire)) return;  // no run served yet: nothing to answer
  if (!world_ || sender != *world_) {
    on_rejected("sensing sample from a participant that is not the world of run " +
                std::to_string(run_));
    return;
  }
  try {
    sample.decode(spec_, run_, round_);
  } catch (const InputError& e) {
    on_rejected(e.what());
    return;
  }
  if (options_.sensing_filter && !options_.sensing_filter(round_)) return;
  // The paper's laws are the core function `sim` calls, on the same doubles (world.h).
  try {
    controller_->command_into(round_, twist_);
    require_twist_shape(twist_, spec_);
  } catch (const std::exception& e) {
    // A broken law ends the program (exit 1) from its main thread, never from here.
    std::lock_guard<std::mutex> lock(mutex_);
    failure_ = std::string("the controller failed at step ") + std::to_string(round_.step) +
               ": " + e.what();
    wake_.notify_all();
    return;
  }
  last_step_.store(round_.step, std::memory_order_relaxed);
  commands_.fetch_add(1, std::memory_order_relaxed);
  const double compute_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - received).count();
  if (!transport_.write_command(run_, round_.step, round_.stage, twist_, compute_s)) {
    spdlog::warn("agent {}: command for step {} not written", options_.agent, round_.step);
  }
}

std::uint64_t AgentLogic::publish_status(AgentState state, const std::string& message) {
  StatusReport status;
  status.agent = options_.agent;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    status.run = run_;
    status.rejected = rejected_;
  }
  status.last_step = last_step_.load(std::memory_order_relaxed);
  status.commands = commands_.load(std::memory_order_relaxed);
  status.state = state;
  status.pid = pid_;
  status.message = message;
  status.scheduling = scheduling_;
  transport_.publish_status(status);
  return status.rejected;
}

int AgentLogic::run(const std::atomic<bool>& stop) {
  bool ready = false;
  bool cut_off = false;
  auto asserted = std::chrono::steady_clock::now();
  auto reported = asserted;
  std::uint64_t reported_rejected = 0;  // rejected_ in the last status written
  auto rejected_since = [this](std::uint64_t seen) {
    std::lock_guard<std::mutex> lock(mutex_);
    return rejected_ != seen;
  };
  // Before any spec, with the QoS of both modes (sextant/dds/qos.h): see run() in the header.
  if (!control_open_) open_control(Mode::kLockstep);
  while (!stop) {
    const auto now = std::chrono::steady_clock::now();
    if (now - asserted > std::chrono::duration<double>(options_.liveliness_period_s)) {
      transport_.assert_liveliness();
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
    // Ready once a run is served and both directions to the world are matched: from then on
    // no sample is lost to discovery (the world starts the clock only when every agent is
    // ready).
    if (!ready && armed_.load(std::memory_order_relaxed) && transport_.control_matched()) {
      ready = true;
      reported_rejected = publish_status(AgentState::kReady, "ready");
      reported = now;
    } else if (ready && (now - reported > kStatusPeriod || rejected_since(reported_rejected))) {
      // The counters (commands, rejected) once a second, and a rejection at the next poll: the
      // world's summary of a short run must not miss what this agent refused.
      reported_rejected = publish_status(AgentState::kReady, "ready");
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
              "agent {}: the world fell silent (its liveliness lapsed: cut off, or gone); "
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
