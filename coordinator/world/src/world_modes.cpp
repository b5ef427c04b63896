// The two ways WorldNode runs the one StepLoop over DDS: lockstep, driven by the thread that
// receives the last command of a round (drive()), with the main thread waking for deadlines
// and resends; and realtime, on a clock with each agent's newest command held (CommandHold).
#include "sextant/world/world_node.h"

#include "sextant/world/rate_watch.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <thread>

namespace sextant::world {

namespace {

/// How often the waiting main thread looks again when nothing wakes it (lockstep).
constexpr std::chrono::milliseconds kLockstepPoll{20};

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// A CommandSource of a function (the realtime clock below).
class FunctionSource : public CommandSource {
 public:
  using Function = std::function<bool(const Round&, std::vector<Twist>&)>;
  explicit FunctionSource(Function f) : f_(std::move(f)) {}
  bool commands(const Round& round, std::vector<Twist>& commands) override {
    return f_(round, commands);
  }

 private:
  Function f_;
};

}  // namespace

void WorldNode::resend_silent() {
  // The sensing writers belong to whoever holds drive_mutex_ (mutex_ after it, as in drive()).
  std::lock_guard<std::mutex> driving(drive_mutex_);
  std::vector<int> silent;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (round_.is_open()) silent = round_.silent(roster_, latest_);
    round_.resent(Clock::now());
  }
  for (int i : silent) {
    if (!transport_->send_sensing(i)) spdlog::warn("world: sensing of agent {} not written again", i);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.resent += silent.size();
}

void WorldNode::drive() {
  std::lock_guard<std::mutex> driving(drive_mutex_);
  try {
    if (stop_->load()) {  // a round interrupted by stop is not applied
      loop_.stop();
      std::lock_guard<std::mutex> lock(mutex_);
      lockstep_done_ = true;
      changed_.notify_all();
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (nlohmann::json& e : round_.collect(latest_, roster_, stats_, false, commands_)) {
        queue_event(std::move(e));
      }
    }
    loop_.complete(commands_);  // (18), then the next round's sensing, then the recording
    if (loop_.finished()) {
      std::lock_guard<std::mutex> lock(mutex_);
      lockstep_done_ = true;
      changed_.notify_all();
    }
  } catch (...) {
    // Never let an exception escape into the middleware's thread: the main thread rethrows.
    std::lock_guard<std::mutex> lock(mutex_);
    round_.close();
    drive_error_ = std::current_exception();
    lockstep_done_ = true;
    changed_.notify_all();
  }
}

int WorldNode::run_lockstep(const std::atomic<bool>& stop) {
  flush_events();
  stop_ = &stop;
  const auto t0 = Clock::now();
  {
    // Round 0 from here; every later round from the thread that completes the one before.
    std::lock_guard<std::mutex> driving(drive_mutex_);
    if (stop || !loop_.begin()) {
      std::lock_guard<std::mutex> lock(mutex_);
      lockstep_done_ = true;
    }
  }
  std::unique_lock<std::mutex> lock(mutex_);
  while (!lockstep_done_) {
    if (stop) {
      round_.close();  // no callback drives again
      break;
    }
    // Rounds that complete without a command (an agent lost or stopped) or time out.
    const auto now = Clock::now();
    const bool timed_out = round_.is_open() && round_.past_deadline(now);
    if (round_.claim(roster_, latest_, timed_out, now)) {
      lock.unlock();
      drive();
      lock.lock();
      continue;
    }
    if (round_.is_open() && round_.resend_due(now)) {
      // Best-effort sensing and command: repeat the sensing of the agents still silent.
      lock.unlock();
      resend_silent();
      lock.lock();
      continue;
    }
    auto wake = now + kLockstepPoll;
    if (round_.is_open()) wake = std::min(wake, round_.next_wake());
    changed_.wait_until(lock, wake);
  }
  const std::exception_ptr error = drive_error_;
  lock.unlock();
  std::lock_guard<std::mutex> driving(drive_mutex_);  // a driver still at work ends first
  if (error) std::rethrow_exception(error);
  stats_.wall_s = seconds_since(t0);
  return finish(stop && loop_.steps_done() < loop_.steps());
}

int WorldNode::run_realtime(const std::atomic<bool>& stop) {
  const double rate_hz = scenario_.realtime_rate_hz();
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / rate_hz));
  announce_clock();
  flush_events();
  const auto t0 = Clock::now();
  std::optional<Clock::time_point> next;
  RateWatch rate(rate_hz);
  // The clock: one round per tick, each agent's newest command held (CommandHold).
  FunctionSource clock([&](const Round& round, std::vector<Twist>& commands) {
    if (stop) return false;
    if (!next) next = Clock::now();
    *next += period;
    std::this_thread::sleep_until(*next);
    const auto now = Clock::now();
    if (const std::optional<double> held = rate.tick(now)) {
      // A window of a second below the rate: said at once (from the first second of the run),
      // not discovered in the summary (docs/runtime.md, "The realtime clock").
      spdlog::warn("world: the clock holds {:.1f} Hz of the {:.1f} Hz asked with {} agents: "
                   "this machine cannot keep the rate (simulated time runs at {:.3g}x wall time)",
                   *held, rate_hz, scenario_.agents(), *held * scenario_.dt);
      std::lock_guard<std::mutex> lock(mutex_);
      queue_event({{"event", "rate_not_held"}, {"measured_hz", *held}, {"rate_hz", rate_hz},
                   {"agents", scenario_.agents()}});
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (now - *next > period) {  // fell behind by more than a tick: do not burst to catch up
      ++stats_.overruns;
      next = now;
    }
    hold_.gather(latest_, round.step, now, stats_, commands);
    return true;
  });
  run_loop(loop_, clock);
  stats_.wall_s = seconds_since(t0);
  if (stats_.overruns > 0) {
    recorder_.event({{"event", "overruns"}, {"count", stats_.overruns}, {"rate_hz", rate_hz}},
                    loop_.world().time());
  }
  return finish(stop && loop_.steps_done() < loop_.steps());
}

void WorldNode::announce_clock() {
  const double rate_hz = scenario_.realtime_rate_hz();
  const double factor = scenario_.realtime_factor();
  if (std::abs(factor - 1.0) <= 1e-9) return;
  // runtime.rate_hz given and not 1 / dt: every tick still advances dt, so simulated time runs
  // at rate_hz * dt of the wall clock.
  spdlog::warn("world: runtime.rate_hz {} with dt {}: simulated time runs at {:.4g}x wall time "
               "({} s of the scenario take {:.4g} s; leave rate_hz out to keep the wall clock)",
               rate_hz, scenario_.dt, factor, scenario_.duration, scenario_.duration / factor);
  recorder_.event({{"event", "clock"}, {"rate_hz", rate_hz}, {"dt", scenario_.dt},
                   {"realtime_factor", factor}},
                  0.0);
}

}  // namespace sextant::world
