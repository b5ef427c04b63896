#include "sextant/world/world_node.h"

#include <signal.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include "sextant/app/log.h"
#include "sextant/app/main.h"
#include "sextant/app/process.h"
#include "sextant/base/error.h"
#include "sextant/launcher/control_channel.h"

namespace sextant::world {

namespace {

/// Observers get the true poses at most this often (and at the start and the end).
constexpr std::chrono::milliseconds kTelemetryPeriod{50};
/// How often the waiting main thread looks again when nothing wakes it (start-up).
constexpr std::chrono::milliseconds kStartPoll{10};

/// An agent's loss or return as the world noticed it, with the wall time of that moment:
/// its "t" is the scenario time of the step that records it, which a realtime world that
/// fell behind (overruns) shifts against the wall clock (docs/reliability.md).
nlohmann::json noticed_now(nlohmann::json event) {
  event["unix_time"] =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  return event;
}

app::ProgressOptions progress_options(const WorldOptions& options) {
  app::ProgressOptions progress;
  progress.quiet = options.quiet;
  progress.format = options.progress;
  return progress;
}

}  // namespace

WorldNode::WorldNode(const Scenario& scenario, const WorldOptions& options,
                     const TransportFactory& make_transport)
    : scenario_(scenario),
      options_(options),
      recorder_(scenario, options.out_dir, mode_name(scenario.runtime.mode)),
      progress_(scenario.steps(), progress_options(options)),
      roster_(scenario.agents(), options.run),
      latest_(scenario.agents()),
      round_(scenario.agents(), scenario.runtime.step_timeout_s),
      hold_(scenario.runtime.max_command_age_s),
      stats_(scenario.agents()),
      expected_(static_cast<size_t>(scenario.agents()), 1),
      loop_(scenario, [this](nlohmann::json line, double t) { fault_event(std::move(line), t); },
            {[this](long step, double t, const WorldState& s) { return observe_step(step, t, s); },
             [this](const Round& round) { open_round(round); },
             [this](const Round& round, const std::vector<Twist>& commands) {
               record_commands(round, commands);
             }}) {
  started_ = Clock::now();
  sensed_.resize(static_cast<size_t>(scenario.agents()));
  if (options.record_commands) {
    commands_csv_.open(options.out_dir + "/commands.csv");
    commands_csv_ << "step,stage,agent,v_B,w_B\n" << std::setprecision(17);
  }
  if (options.control_fd >= 0) {
    ::signal(SIGPIPE, SIG_IGN);  // a launcher gone shows as a failed write
    control_fd_ = options.control_fd;
  }
  transport_ = make_transport(*this);
  transport_->publish_specs(agent_specs(scenario), options.run, scenario.runtime.mode);
}

WorldNode::~WorldNode() { transport_.reset(); }  // no callback reaches a half-destroyed world

void WorldNode::reject_locked(Rejection cause, const std::string& what) {
  // Logged at a bounded rate, counted by cause, never fatal.
  const std::uint64_t count = stats_.reject(cause);
  if (app::worth_logging(count)) {
    spdlog::error("world: rejected {} (rejected so far: {})", what, count);
  }
}

void WorldNode::on_rejected(const std::string& what) {
  std::lock_guard<std::mutex> lock(mutex_);
  reject_locked(Rejection::kMalformed, what);
}

void WorldNode::flush_events() {
  std::vector<nlohmann::json> events;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    events.swap(pending_events_);
  }
  for (nlohmann::json& e : events) recorder_.event(std::move(e), loop_.world().time());
}

void WorldNode::fault_event(nlohmann::json line, double t) {
  if (control_fd_) {
    // The launcher carries out kills on the processes (run --kill-processes).
    const std::string event = line.value("event", "");
    const int agent = line.value("agent", -1);
    using launcher::ProcessAction;
    if (event == "agent_killed" || event == "agent_restarted") {
      const ProcessAction action{event == "agent_killed" ? ProcessAction::Kind::kKill
                                                         : ProcessAction::Kind::kRestart,
                                 agent};
      if (!launcher::ControlWriter(*control_fd_).write(action)) {
        spdlog::warn("world: could not tell the launcher to {} agent {}",
                     event == "agent_killed" ? "kill" : "restart", agent);
      }
    }
  }
  recorder_.event(std::move(line), t);
}

void WorldNode::on_command(CommandSample&& sample) {
  const auto now = Clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  const int n = roster_.agents();
  if (sample.agent < 0 || sample.agent >= n) {
    reject_locked(Rejection::kUnknownAgent, "command sample from agent " +
                                                std::to_string(sample.agent) +
                                                ": no such agent (agents: " + std::to_string(n) + ")");
    return;
  }
  if (sample.run != options_.run) {
    reject_locked(Rejection::kForeignRun,
                  "command sample from agent " + std::to_string(sample.agent) + " of run " +
                      std::to_string(sample.run) + ", this run is " + std::to_string(options_.run));
    return;
  }
  if (!roster_.sent_by(sample.agent, sample.writer)) {
    // Only the participant that announced itself as agent i speaks for it (docs/security.md).
    reject_locked(Rejection::kForeignSender,
                  "command sample for agent " + std::to_string(sample.agent) +
                      " from a participant that is not agent " + std::to_string(sample.agent));
    return;
  }
  const int agent = sample.agent;
  const long step = sample.step;
  const int stage = sample.stage;
  // An older or repeated answer: the newest one is held.
  if (!latest_.offer(agent, step, stage, std::move(sample.twist), now)) return;
  stats_.command_received(agent, sample.compute_time_s);
  if (auto event = roster_.answered(agent, step)) queue_event(std::move(*event));
  if (scenario_.runtime.mode != Mode::kLockstep || step != round_.step() ||
      stage != round_.stage()) {
    return;
  }
  // The last answer of the round applies it right here, on the receive thread, instead of
  // waking the main thread (one thread hop less per step).
  if (!round_.claim(roster_, latest_, false, now)) return;
  lock.unlock();
  drive();
}

void WorldNode::on_status(const StatusSample& sample, const WriterId& writer) {
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    if (auto event = roster_.on_status(sample, writer)) {
      queue_event(noticed_now(std::move(*event)));
    }
  } catch (const InputError& e) {
    reject_locked(Rejection::kUnknownAgent, e.what());
    return;
  }
  changed_.notify_all();
}

void WorldNode::on_liveliness(const WriterId& writer, bool lost, bool back) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto event = roster_.on_liveliness(writer, lost, back);
  if (!event) return;
  if ((*event)["event"] == "agent_lost") {
    spdlog::warn("world: agent {} lost (its liveliness lease expired)", (*event)["agent"].get<int>());
  }
  queue_event(noticed_now(std::move(*event)));
  changed_.notify_all();
}

bool WorldNode::wait_until_ready(const std::atomic<bool>& stop) {
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(options_.start_timeout_s));
  const int n = scenario_.agents();
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop) {
    int ready = 0;
    for (int i = 0; i < n; ++i) ready += roster_.ready(i) && transport_->sensing_matched(i);
    if (ready == n && transport_->command_writers() >= n) return true;
    if (Clock::now() > deadline) {
      std::string missing;
      for (int i = 0; i < n; ++i) {
        if (!roster_.ready(i) || !transport_->sensing_matched(i)) {
          missing += (missing.empty() ? "" : ", ") + std::to_string(i);
        }
      }
      spdlog::error("world: agents not ready after {} s: {}", options_.start_timeout_s, missing);
      queue_event({{"event", "start_timeout"}, {"missing", missing}});
      return false;
    }
    changed_.wait_for(lock, kStartPoll);
  }
  return false;
}

int WorldNode::run(const std::atomic<bool>& stop) {
  if (!options_.quiet) {
    std::cout << "world: " << scenario_.name << ", " << scenario_.agents() << " agents, "
              << mode_name(scenario_.runtime.mode) << ", domain " << transport_->domain()
              << "; waiting for every agent to match" << std::endl;
  }
  const bool ready = wait_until_ready(stop);
  stats_.startup_s = std::chrono::duration<double>(Clock::now() - started_).count();
  if (options_.launch_time_ns > 0) {
    const auto launched = std::chrono::system_clock::time_point(
        std::chrono::duration_cast<std::chrono::system_clock::duration>(
            std::chrono::nanoseconds(options_.launch_time_ns)));
    stats_.startup_s =
        std::chrono::duration<double>(std::chrono::system_clock::now() - launched).count();
  }
  if (!ready) {
    flush_events();
    recorder_.observe(0, 0.0, loop_.world().state(), true);
    finish(stop.load());
    return 1;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_event({{"event", "all_matched"}, {"agents", scenario_.agents()},
                 {"startup_s", stats_.startup_s}});
  }
  if (!options_.quiet) {
    std::cout << "world: all " << scenario_.agents() << " agents matched after "
              << stats_.startup_s << " s" << std::endl;
  }
  return scenario_.runtime.mode == Mode::kLockstep ? run_lockstep(stop) : run_realtime(stop);
}

void WorldNode::open_round(const Round& round) {
  const auto now = Clock::now();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (int i = 0; i < scenario_.agents(); ++i) expected_[i] = loop_.answers(i);
    if (scenario_.runtime.mode == Mode::kLockstep) {
      round_.open(round.step, round.stage, expected_, now);
      // No answer to wait for (every agent killed or its sample dropped by a fault): no
      // command will complete the round, so wake the main thread to complete it now.
      if (round_.complete(roster_, latest_)) changed_.notify_all();
    } else {
      hold_.sensing_sent(round.step, now);
    }
  }
  publish_sensing(round);
  round_.published(Clock::now());  // only the round's owner (this thread) touches the time
}

void WorldNode::publish_sensing(const Round& round) {
  // Every sample first, then the writes back to back: the agents start nearly together.
  const WorldModel& world = *round.world;
  const bool global = scenario_.law == Law::kGlobal;
  static const Eigen::MatrixXd kNoCompass;
  const int n = scenario_.agents();
  for (int i = 0; i < n; ++i) {
    // Exactly the doubles WorldModel::sense produces, into the same buffers every round; the
    // compass only for law (8).
    world.sense(i, sensed_[i], sense_workspace_);
    transport_->prepare_sensing(i, round.step, round.stage, world.time(), sensed_[i],
                                global ? world.compass(i) : kNoCompass);
  }
  // The writes start at a different agent every round: an agent written late in one round is
  // written early in the next, so that realtime's late commands do not fall on the agents of
  // the high ids (docs/runtime.md, "The realtime clock"). The doubles do not depend on it.
  const int first = static_cast<int>(round.step % n);
  for (int k = 0; k < n; ++k) {
    const int i = (first + k) % n;
    if (!expected_[i]) continue;  // killed, or its sample dropped by a scripted fault
    if (!transport_->send_sensing(i)) {
      spdlog::warn("world: sensing of agent {} at step {} not written", i, round.step);
    }
  }
}

bool WorldNode::observe_step(long step, double t, const WorldState& state) {
  if (scenario_.runtime.mode == Mode::kRealtime) {
    const long window = std::max(1L, std::lround(1.0 / scenario_.dt));  // steps per second
    if (step > 0 && (step % window == 0 || step == loop_.steps())) {
      std::lock_guard<std::mutex> lock(mutex_);
      for (nlohmann::json& e : stats_.close_window(window)) queue_event(std::move(e));
    }
  }
  flush_events();
  recorder_.observe(step, t, state, step == loop_.steps());
  publish_telemetry(step == 0 || step == loop_.steps(), false);
  if (progress_.due(step)) {
    const FormationErrors e = formation_errors(scenario_, state);
    progress_.report(step, t, e.bearing, e.sync);
  }
  return true;
}

void WorldNode::record_commands(const Round& round, const std::vector<Twist>& commands) {
  if (!commands_csv_.is_open()) return;
  auto join = [](const Eigen::VectorXd& x) {
    std::ostringstream out;
    out << std::setprecision(17);
    for (Eigen::Index k = 0; k < x.size(); ++k) out << (k ? " " : "") << x(k);
    return out.str();
  };
  for (size_t i = 0; i < commands.size(); ++i) {
    commands_csv_ << round.step << ',' << round.stage << ',' << i << ',' << join(commands[i].v)
                  << ',' << join(commands[i].w) << '\n';
  }
}

void WorldNode::publish_telemetry(bool force, bool finished) {
  const auto now = Clock::now();
  if (!force && now - last_telemetry_ < kTelemetryPeriod) return;
  last_telemetry_ = now;
  const WorldModel& world = loop_.world();
  const FormationErrors e = formation_errors(scenario_, world.state());
  transport_->publish_telemetry(world.state(), world.step(), loop_.steps(), world.time(),
                                e.bearing, e.sync, finished);
}

int WorldNode::finish(bool interrupted) {
  const SimulationResult result = loop_.finish();
  const long steps = result.steps;
  // A run that ended early records its last state (the contract's last row is the end).
  if (result.diverged || interrupted) {
    recorder_.observe(steps, steps * scenario_.dt, result.final_state, true);
  }
  if (result.diverged) {
    recorder_.event({{"event", "diverged"}, {"step", steps}}, steps * scenario_.dt);
  }
  flush_events();
  if (interrupted) {
    recorder_.event({{"event", "interrupted"}, {"step", steps}}, loop_.world().time());
  }
  publish_telemetry(true, true);
  nlohmann::json lost = nlohmann::json::array();
  nlohmann::json totals;
  nlohmann::json agent_scheduling = nlohmann::json::array();
  nlohmann::json extra;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (int i = 0; i < scenario_.agents(); ++i) {
      // An agent dead by the script at the end (a kill without restart, or one whose process
      // `run --kill-processes` ended) is not a failure of the run.
      if (!roster_.live(i) && !loop_.faults().killed(i, steps)) lost.push_back(i);
      agent_scheduling.push_back(roster_.scheduling(i));
    }
    totals = stats_.command_totals(roster_);
    extra = stats_.summary_fields(steps);
  }
  recorder_.event(std::move(totals), loop_.world().time());
  const bool failed =
      result.diverged || interrupted || !lost.empty() || steps < loop_.steps();
  extra["diverged"] = result.diverged;
  extra["interrupted"] = interrupted;
  extra["agents_lost"] = lost;
  extra["domain"] = transport_->domain();
  extra["discovery"] = options_.discovery;
  extra["topics"] = options_.topics;
  extra["scheduling"] = {{"world", app::process_scheduling()}, {"agents", agent_scheduling}};
  if (scenario_.runtime.mode == Mode::kRealtime) {
    // The clock as asked (rate_hz, and rate_hz * dt: 1 keeps the wall clock) and as held.
    extra["rate_hz"] = scenario_.realtime_rate_hz();
    extra["realtime_factor"] = scenario_.realtime_factor();
    if (stats_.wall_s > 0.0 && steps > 0) {
      extra["achieved_rate_hz"] = static_cast<double>(steps) / stats_.wall_s;
      extra["achieved_realtime_factor"] = steps * scenario_.dt / stats_.wall_s;
    }
  }
  if (!result.faults.is_null()) extra["faults"] = result.faults;
  recorder_.finish(result.final_state, steps, extra);
  // The record is complete: what follows is leaving the domain (DdsWorldTransport).
  app::outputs_complete(failed ? 1 : 0);
  return failed ? 1 : 0;
}

}  // namespace sextant::world
