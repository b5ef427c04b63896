// Distributed runtime benchmarks (docs/performance.md, "Distributed runtime"), all in one run:
//   RawRoundTrip/M    the baseline: a Sensing sample out and a Command back between two
//                     processes over Fast DDS with the runtime's QoS and profile (SHM),
//                     listener callbacks; M = 0: the main thread waits on a condition variable
//                     for each answer, M = 1: the next ping goes out from the listener that
//                     received the answer (the mechanism of the driven lockstep world).
//   RawFanOut/N       the same exchange as one lockstep round in bare Fast DDS: one process
//                     writes a Sensing sample to each of N echo processes (a topic each) and
//                     writes the next round from the listener that received the last of the N
//                     Commands; no law, no validation, no integration, no recording. The floor
//                     of LockstepStep/N on this machine and middleware.
//   LockstepStep/N    `sextant run` of an N-agent formation in lockstep: wall time per step
//                     (world publishes Sensing(k) -> every Command(k) back -> integrate ->
//                     record), the exchange alone, and the start-up time until every agent
//                     matched.
//   ScaleStep/N/D     `sextant run` as a user types it (lockstep, the launcher's defaults;
//                     D = 0: --discovery simple, 1: --discovery server, 2: the default auto)
//                     for N up to 256: start-up, step, step per agent, against RawFanOut/N of
//                     the same run, and the proportional set size (PSS) and threads of every
//                     agent process, sampled while the run goes; x_fanout compares the means,
//                     x_fanout_p50 the medians (summary.json exchange_p50_us, RawFanOut p50).
// The last argument of each is the scheduling of every process involved: 0 SCHED_OTHER, 1
// SCHED_RR priority 1, 2 SCHED_BATCH; for LockstepStep `sextant run --scheduling normal`,
// `--rt-priority 1`, `--scheduling batch` (the default of lockstep), so that each lockstep row
// has its baselines under the same scheduling.
// The pong side of the round trip is this program re-executed with --pong.
#include <benchmark/benchmark.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include <sextant/msg/commandPubSubTypes.h>
#include <sextant/msg/sensingPubSubTypes.h>

#include "sextant/dds/endpoints.h"
#include "sextant/dds/participant.h"
#include "sextant/dds/qos.h"

namespace {

using sextant::Mode;
using sextant::msg::Command;
using sextant::msg::CommandPubSubType;
using sextant::msg::Sensing;
using sextant::msg::SensingPubSubType;
using PingWriter = sextant::dds::TopicWriter<Sensing, SensingPubSubType>;
using PingReader = sextant::dds::TopicReader<Sensing, SensingPubSubType>;
using PongWriter = sextant::dds::TopicWriter<Command, CommandPubSubType>;
using PongReader = sextant::dds::TopicReader<Command, CommandPubSubType>;
namespace dds = sextant::dds;
using Clock = std::chrono::steady_clock;

/// --domain=D of this program: the baselines' domain; the lockstep runs use D + 1. The default
/// is clear of the tests' domains (139-163).
int g_domain = 70;
int bench_domain() { return g_domain; }

// The round trip uses exactly what a lockstep round uses: the ping is a Sensing sample on the
// sensing QoS (sextant::dds::writer_qos / reader_qos, docs/runtime.md), shaped as in
// LockstepStep (three neighbours, d = 3: 3 + 9 doubles each), the pong a Command on the command
// QoS, both over the loopback profile (data sharing).
Sensing ping_sample() {
  Sensing s;
  s.agent(0);
  s.run(1);
  s.dimension(3);
  s.t(0.0);
  for (int j = 1; j <= 3; ++j) {
    sextant::msg::NeighbourSensing n;
    n.neighbour(j);
    n.g_B({0.6, 0.0, 0.8});
    n.R_B_Bj({1, 0, 0, 0, 1, 0, 0, 0, 1});
    s.neighbours().push_back(n);
  }
  return s;
}

/// The echo process: every ping is answered with a Command straight from the listener
/// callback, as an agent answers (without the law and the validation). `index` < 0: the one
/// echo of RawRoundTrip (topic bench/ping); otherwise echo `index` of RawFanOut (topic
/// bench/ping/<index>, its answers carry agent = index).
std::string ping_topic(int index) {
  return index < 0 ? std::string("bench/ping") : "bench/ping/" + std::to_string(index);
}

volatile sig_atomic_t g_pong_stop = 0;  // SIGTERM to an echo: leave as if the pinger had gone

int pong_main(int index, bool client) {
  struct sigaction stop {};
  stop.sa_handler = [](int) { g_pong_stop = 1; };
  ::sigaction(SIGTERM, &stop, nullptr);
  dds::ParticipantOptions options;
  options.domain = bench_domain();
  options.participant_id = index < 0 ? 2 : 1 + index;
  options.name = "dds_bench-pong";
  // As an agent of `sextant run`: announced to the measuring participant (id 0 or 1) only, or
  // a client of its discovery server.
  options.max_peer_id = 1;
  if (client) options.discovery = dds::Discovery::kClient;
  dds::Participant participant(options);
  PongWriter pong(participant, "bench/pong",
                  dds::writer_qos(dds::TopicKind::kCommand, Mode::kLockstep));
  std::mutex mutex;
  std::condition_variable changed;
  bool seen = false, gone = false;
  Command answer;
  answer.agent(std::max(index, 0));
  answer.run(1);
  answer.v_B({0.1, 0.2, 0.3});
  answer.w_B({0.4, 0.5, 0.6});
  PingReader ping(
      participant, ping_topic(index), dds::reader_qos(dds::TopicKind::kSensing, Mode::kLockstep),
      [&](const Sensing& s, const auto&) {
        answer.step(s.step());
        pong.write(answer);
      },
      nullptr,
      [&](int count) {
        std::lock_guard<std::mutex> lock(mutex);
        if (count > 0) seen = true;
        if (count == 0 && seen) gone = true;
        changed.notify_one();
      });
  {
    // Asleep until the pinging side leaves: no wake-ups of its own beside the middleware's.
    // A SIGTERM (the benchmark failed, or died: PR_SET_PDEATHSIG) is seen within 200 ms, so
    // the participant is deleted and its shared-memory segments with it.
    std::unique_lock<std::mutex> lock(mutex);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(600);
    while (!gone && g_pong_stop == 0 && std::chrono::steady_clock::now() < deadline) {
      changed.wait_for(lock, std::chrono::milliseconds(200), [&] { return gone; });
    }
  }
  // Leave only after the pinging participant is gone too: 32 echoes leaving while it still
  // runs its lease checks once tripped an assertion inside Fast DDS 2.9.1
  // (PDP::check_remote_participant_liveliness on a participant proxy already released).
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  return 0;
}

// Scheduling classes of the last benchmark argument.
constexpr int kNormal = 0, kRoundRobin = 1, kBatch = 2, kClasses = 3;

// Raw round trips (p50, us) of this run, per scheduling class: the baseline of LockstepStep.
double g_raw_p50_us[kClasses] = {};     // driven: next ping from the listener (as the world)
double g_raw_cv_p50_us[kClasses] = {};  // main thread writes, waits on a condition variable
// Bare Fast DDS fan-out rounds of this run (mean, us; LockstepStep reports a mean step too),
// per scheduling class and N: the floor of LockstepStep/N.
std::map<int, double> g_fanout_mean_us[kClasses];
std::map<int, double> g_fanout_p50_us;  // RawFanOut/N/batch: median round after its warm-up
std::map<int, double> g_fanout_startup_s;  // batch: until every echo matched, per N

/// The calling thread runs scheduling class `klass` while in scope (kRoundRobin: SCHED_RR 1,
/// kBatch: SCHED_BATCH); threads and processes started meanwhile inherit it.
class SchedulingScope {
 public:
  SchedulingScope(benchmark::State& state, int klass) {
    if (klass == kNormal) return;
    sched_param p{};
    p.sched_priority = klass == kRoundRobin ? 1 : 0;
    if (::sched_setscheduler(0, klass == kRoundRobin ? SCHED_RR : SCHED_BATCH, &p) != 0) {
      state.SkipWithError("SCHED_RR not permitted (needs root, CAP_SYS_NICE or RLIMIT_RTPRIO)");
      return;
    }
    active_ = true;
  }
  ~SchedulingScope() {
    if (!active_) return;
    sched_param p{};
    ::sched_setscheduler(0, SCHED_OTHER, &p);
  }
  bool failed(const benchmark::State& state) const { return state.error_occurred(); }

 private:
  bool active_ = false;
};

/// Starts echo process `index` (this program with --pong; -1: RawRoundTrip's one echo).
pid_t spawn_echo(int index, bool client = false) {
  const pid_t parent = ::getpid();
  const pid_t child = ::fork();
  if (child == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // an echo never outlives the benchmark
    if (::getppid() != parent) ::_exit(1);
    const std::string arg = std::to_string(index);
    const std::string domain = "--domain=" + std::to_string(bench_domain());
    ::execl("/proc/self/exe", "dds_bench", "--pong", arg.c_str(), domain.c_str(),
            client ? "client" : "simple", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return child;
}

/// The options of the measuring side's participant.
dds::ParticipantOptions measuring_participant(int participant_id, const char* name) {
  dds::ParticipantOptions options;
  options.domain = bench_domain();
  options.participant_id = participant_id;
  options.name = name;
  return options;
}

/// range(0) = 0: the main thread writes the ping and waits on a condition variable for the
/// pong (the runtime before the driven lockstep); 1: driven, the next ping is written from the
/// listener callback that received the pong (what the world does now). 200 warm-up rounds,
/// then 5000 measured.
void RawRoundTrip(benchmark::State& state) {
  const bool driven = state.range(0) == 1;
  const int klass = static_cast<int>(state.range(1));
  SchedulingScope scheduling(state, klass);
  if (scheduling.failed(state)) return;
  const int warm = 200, measured = 5000, total = warm + measured;
  const pid_t child = spawn_echo(-1);
  std::vector<double> rtts;
  {
    dds::Participant participant(measuring_participant(1, "dds_bench-ping"));
    std::mutex mutex;
    std::condition_variable answered;
    std::vector<Clock::time_point> sent(static_cast<size_t>(total) + 1);
    std::vector<double> all(static_cast<size_t>(total) + 1, 0.0);
    long last = 0;
    Sensing sample = ping_sample();
    std::unique_ptr<PingWriter> ping;
    auto send = [&](long k) {
      sample.step(k);
      sent[k] = Clock::now();
      ping->write(sample);
    };
    PongReader pong(participant, "bench/pong",
                    dds::reader_qos(dds::TopicKind::kCommand, Mode::kLockstep),
                    [&](const Command& c, const auto&) {
                      const auto now = Clock::now();
                      const long k = static_cast<long>(c.step());
                      if (k < 1 || k > total) return;
                      all[k] = std::chrono::duration<double>(now - sent[k]).count();
                      if (driven && k < total) send(k + 1);
                      std::lock_guard<std::mutex> lock(mutex);
                      last = k;
                      if (!driven || k == total) answered.notify_one();
                    });
    ping = std::make_unique<PingWriter>(participant, "bench/ping",
                                        dds::writer_qos(dds::TopicKind::kSensing, Mode::kLockstep));
    while (ping->matched() == 0 || pong.matched() == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // discovery settles
    for (auto _ : state) {
      const auto t0 = Clock::now();
      if (driven) {
        send(1);
        std::unique_lock<std::mutex> lock(mutex);
        if (!answered.wait_for(lock, std::chrono::seconds(60), [&] { return last == total; })) {
          state.SkipWithError("round trips stalled");
          break;
        }
      } else {
        for (long k = 1; k <= total; ++k) {
          send(k);
          std::unique_lock<std::mutex> lock(mutex);
          if (!answered.wait_for(lock, std::chrono::seconds(5), [&] { return last == k; })) {
            state.SkipWithError("no pong within 5 s");
            break;
          }
        }
      }
      state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count() / total);
    }
    ping.reset();
    rtts.assign(all.begin() + 1 + warm, all.end());
  }
  int status = 0;
  ::waitpid(child, &status, 0);  // the pong leaves when the ping participant is gone
  std::sort(rtts.begin(), rtts.end());
  const double p50 = rtts[rtts.size() / 2];
  (driven ? g_raw_p50_us : g_raw_cv_p50_us)[klass] = p50 * 1e6;
  state.counters["p50_us"] = p50 * 1e6;
  state.counters["p90_us"] = rtts[rtts.size() * 9 / 10] * 1e6;
  state.counters["p99_us"] = rtts[rtts.size() * 99 / 100] * 1e6;
}
BENCHMARK(RawRoundTrip)->ArgsProduct({{0, 1}, {kNormal, kRoundRobin, kBatch}})->UseManualTime()->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

/// What one process of a run holds: its proportional set size (Pss of /proc/PID/smaps_rollup,
/// the shared pages divided among the processes sharing them) and its threads.
struct Footprint {
  double pss_mb = 0.0;
  int threads = 0;
};
std::optional<Footprint> footprint(pid_t pid) {
  std::ifstream smaps("/proc/" + std::to_string(pid) + "/smaps_rollup");
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  Footprint f;
  bool pss = false, threads = false;
  for (std::string line; std::getline(smaps, line);) {
    if (line.rfind("Pss:", 0) == 0) {
      f.pss_mb = std::stod(line.substr(4)) / 1024.0;  // kB
      pss = true;
    }
  }
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("Threads:", 0) == 0) {
      f.threads = std::stoi(line.substr(8));
      threads = true;
    }
  }
  if (!pss || !threads) return std::nullopt;
  return f;
}

/// The mean and the largest footprint over `pids` (those still there).
struct Footprints {
  double mean_pss_mb = 0.0, max_pss_mb = 0.0, mean_threads = 0.0;
  int processes = 0;
};
Footprints footprints(const std::vector<pid_t>& pids) {
  Footprints all;
  for (pid_t pid : pids) {
    const auto f = footprint(pid);
    if (!f) continue;
    ++all.processes;
    all.mean_pss_mb += f->pss_mb;
    all.max_pss_mb = std::max(all.max_pss_mb, f->pss_mb);
    all.mean_threads += f->threads;
  }
  if (all.processes > 0) {
    all.mean_pss_mb /= all.processes;
    all.mean_threads /= all.processes;
  }
  return all;
}

/// range(0) = N echo processes, range(1) = scheduling class. One round: N Sensing writes back
/// to back (a topic per echo, as the world's sensing topics), then the N Commands back on one
/// topic; the listener that receives the last of them writes the next round (as the driven
/// lockstep world does). 200 warm-up rounds, then 2000 measured.
void RawFanOut(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int klass = static_cast<int>(state.range(1));
  SchedulingScope scheduling(state, klass);
  if (scheduling.failed(state)) return;
  const int warm = 200, measured = 2000, total = warm + measured;
  std::vector<pid_t> children;
  const auto spawned = Clock::now();
  // Discovery as `sextant run --discovery auto` chooses it: above 32, the measuring side is the
  // discovery server and every echo its client.
  const bool server = n > 32;
  for (int i = 0; i < n; ++i) children.push_back(spawn_echo(i, server));
  std::vector<double> rounds;
  Footprints echoes;
  try {
    dds::ParticipantOptions options = measuring_participant(0, "dds_bench-fanout");
    options.max_peer_id = n;  // its echoes have ids 1..n (as the world announces to its agents)
    if (server) options.discovery = dds::Discovery::kServer;
    dds::Participant participant(options);
    std::mutex mutex;
    std::condition_variable finished;
    std::vector<Clock::time_point> sent(static_cast<size_t>(total) + 1);
    std::vector<double> all(static_cast<size_t>(total) + 1, 0.0);
    std::vector<long> answered(static_cast<size_t>(n), 0);  // newest round answered, per echo
    long round = 0, missing = 0;
    bool done = false;
    std::vector<Sensing> samples(static_cast<size_t>(n), ping_sample());
    std::vector<std::unique_ptr<PingWriter>> pings;
    auto send = [&](long k) {  // called with `mutex` held
      round = k;
      missing = n;
      sent[k] = Clock::now();
      for (int i = 0; i < n; ++i) {
        samples[i].agent(i);
        samples[i].step(k);
        pings[i]->write(samples[i]);
      }
    };
    PongReader pong(participant, "bench/pong",
                    dds::reader_qos(dds::TopicKind::kCommand, Mode::kLockstep),
                    [&](const Command& c, const auto&) {
                      const auto now = Clock::now();
                      std::lock_guard<std::mutex> lock(mutex);
                      const long k = static_cast<long>(c.step());
                      const int i = c.agent();
                      if (i < 0 || i >= n || k != round || answered[i] == k) return;
                      answered[i] = k;
                      if (--missing > 0) return;
                      all[k] = std::chrono::duration<double>(now - sent[k]).count();
                      if (k < total) {
                        send(k + 1);
                      } else {
                        done = true;
                        finished.notify_one();
                      }
                    });
    for (int i = 0; i < n; ++i) {
      pings.push_back(std::make_unique<PingWriter>(
          participant, ping_topic(i), dds::writer_qos(dds::TopicKind::kSensing, Mode::kLockstep)));
    }
    const auto match_deadline = Clock::now() + std::chrono::seconds(300);
    auto all_matched = [&] {
      for (const auto& p : pings) {
        if (p->matched() == 0) return false;
      }
      return pong.matched() >= n;
    };
    while (!all_matched()) {
      if (Clock::now() > match_deadline) {
        state.SkipWithError("echo processes not matched within 300 s");
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    // The floor of a run's start-up: N bare processes, each one participant with a reader and
    // a writer, from the first fork until every one is matched both ways.
    state.counters["startup_s"] = std::chrono::duration<double>(Clock::now() - spawned).count();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // discovery settles
    echoes = footprints(children);
    long resent = 0;
    for (auto _ : state) {
      if (state.error_occurred()) break;
      const auto t0 = Clock::now();
      std::unique_lock<std::mutex> lock(mutex);
      send(1);
      // Best effort, as the runtime: a round that has not moved for 10 ms is written again to
      // the echoes that have not answered it (the world's resend, WorldNode::kResendPeriod).
      const auto deadline = t0 + std::chrono::seconds(120);
      long seen = round;
      while (!done && Clock::now() < deadline) {
        if (finished.wait_for(lock, std::chrono::milliseconds(10), [&] { return done; })) break;
        if (round != seen) {
          seen = round;
          continue;
        }
        for (int i = 0; i < n; ++i) {
          if (answered[i] != round) {
            pings[i]->write(samples[i]);
            ++resent;
          }
        }
      }
      if (!done) {
        state.SkipWithError("fan-out rounds stalled for 120 s");
        break;
      }
      state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count() / total);
    }
    state.counters["resent"] = static_cast<double>(resent);
    {
      std::lock_guard<std::mutex> lock(mutex);
      round = -1;  // late answers are ignored from now on
    }
    pings.clear();
    if (done) rounds.assign(all.begin() + 1 + warm, all.end());
  } catch (const std::exception& e) {
    // E.g. the discovery server's port still held: the echoes are told to leave (they would
    // wait for a pinger that never comes), and the row is skipped, not the whole run.
    for (pid_t child : children) ::kill(child, SIGTERM);
    state.SkipWithError(e.what());
  }
  for (pid_t child : children) {
    int status = 0;
    ::waitpid(child, &status, 0);  // each echo leaves when the fan-out participant is gone
  }
  if (rounds.empty()) return;
  std::sort(rounds.begin(), rounds.end());
  const double p50 = rounds[rounds.size() / 2];
  double mean = 0.0;
  for (double r : rounds) mean += r / static_cast<double>(rounds.size());
  g_fanout_mean_us[klass][n] = mean * 1e6;
  if (klass == kBatch) g_fanout_p50_us[n] = p50 * 1e6;
  g_fanout_startup_s[n] = state.counters["startup_s"];
  state.counters["mean_us"] = mean * 1e6;
  state.counters["us_per_echo"] = mean * 1e6 / n;
  state.counters["pss_mb"] = echoes.mean_pss_mb;  // per echo process, once matched
  state.counters["threads"] = echoes.mean_threads;
  state.counters["p50_us"] = p50 * 1e6;
  state.counters["p90_us"] = rounds[rounds.size() * 9 / 10] * 1e6;
  const double raw = g_raw_p50_us[klass], raw_cv = g_raw_cv_p50_us[klass];
  if (raw > 0.0) state.counters["x_raw_rtt"] = mean * 1e6 / raw;  // as LockstepStep: mean / p50
  if (raw_cv > 0.0) state.counters["x_raw_rtt_cv"] = mean * 1e6 / raw_cv;
}
BENCHMARK(RawFanOut)->ArgsProduct({{2, 8, 32}, {kNormal, kRoundRobin, kBatch}})->UseManualTime()->Iterations(1)
    ->Unit(benchmark::kMicrosecond);
// The floor of ScaleStep: batch, the scheduling of a lockstep run by default.
BENCHMARK(RawFanOut)->ArgsProduct({{64, 128, 256}, {kBatch}})->UseManualTime()->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

/// A bearing-rigid 3-D formation of n agents: vertex i >= 1 sees up to three predecessors
/// (two bearings already fix a new point; the third makes it robust), generic positions.
std::string formation_scenario(int n, long steps) {
  std::mt19937 rng(1234 + n);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::ostringstream out;
  out.precision(17);
  out << "name: bench-" << n << "\nformation:\n  dimension: 3\n  positions:\n";
  for (int i = 0; i < n; ++i) {
    out << "    - [" << unit(rng) << ", " << unit(rng) << ", " << unit(rng) << "]\n";
  }
  out << "  edges: [";
  bool first = true;
  for (int i = 1; i < n; ++i) {
    for (int j = std::max(0, i - 3); j < i; ++j) {
      out << (first ? "" : ", ") << "[" << j << ", " << i << "]";
      first = false;
    }
  }
  out << "]\ncontrol: {law: frameless, gain: 1.0}\n"
      << "initial:\n  positions: {random: {seed: 7, spread: 2.0}}\n"
      << "  orientations: {random: {seed: 8, max_angle_deg: 60}}\n"
      << "integration: {dt: 0.01, duration: " << steps * 0.01 << "}\n";
  return out.str();
}

/// One `sextant run` of the benchmark formation in lockstep with `options`, its numbers from
/// summary.json (wall_s: the whole command); false with a skip message when the run fails.
struct RunNumbers {
  double step_us = 0.0, exchange_us = 0.0, exchange_p50_us = 0.0, startup_s = 0.0, wall_s = 0.0;
};
bool run_formation(benchmark::State& state, const std::string& dir, const std::string& scenario,
                   int n, const std::string& options, RunNumbers& numbers) {
  const std::string out = dir + "/run-" + std::to_string(n);
  const std::string command = std::string("'") + SEXTANT_CLI + "' run '" + scenario + "' --out '" +
                              out + "' --quiet --no-plot --domain " +
                              std::to_string(bench_domain() + 1) + options + " > '" + dir +
                              "/run.log' 2>&1";
  const auto started = std::chrono::steady_clock::now();
  if (std::system(command.c_str()) != 0) {
    state.SkipWithError(("sextant run failed; see " + dir + "/run.log").c_str());
    return false;
  }
  numbers.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::ifstream in(out + "/summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  numbers.step_us = summary.at("step_wall_us").get<double>();
  numbers.exchange_us = summary.at("exchange_us").get<double>();
  numbers.exchange_p50_us = summary.at("exchange_p50_us").get<double>();
  numbers.startup_s = summary.at("startup_s").get<double>();
  state.SetIterationTime(numbers.step_us * 1e-6);
  return true;
}

/// A directory of this benchmark process in the temporary directory, holding the benchmark
/// formation's scenario of n agents for `steps` steps (formation_scenario); removed with it.
class FormationDir {
 public:
  FormationDir(const std::string& name, int n, long steps)
      : dir_((std::filesystem::temp_directory_path() /
              ("sextant-" + name + "-" + std::to_string(::getpid())))
                 .string()),
        scenario_(dir_ + "/formation-" + std::to_string(n) + ".yaml") {
    std::filesystem::create_directories(dir_);
    std::ofstream(scenario_) << formation_scenario(n, steps);
  }
  ~FormationDir() {
    std::error_code error;
    std::filesystem::remove_all(dir_, error);
  }
  FormationDir(const FormationDir&) = delete;
  FormationDir& operator=(const FormationDir&) = delete;
  const std::string& dir() const { return dir_; }
  const std::string& scenario() const { return scenario_; }

 private:
  std::string dir_;
  std::string scenario_;
};

void LockstepStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int klass = static_cast<int>(state.range(1));
  const char* scheduling = klass == kRoundRobin ? " --rt-priority 1"
                           : klass == kBatch    ? " --scheduling batch"
                                                : " --scheduling normal";
  const FormationDir files("dds-bench", n, 1000);
  RunNumbers numbers;
  for (auto _ : state) {
    if (!run_formation(state, files.dir(), files.scenario(), n, scheduling, numbers)) return;
  }
  const double step_us = numbers.step_us;
  state.counters["startup_s"] = numbers.startup_s;
  state.counters["exchange_us"] = numbers.exchange_us;
  const double raw = g_raw_p50_us[klass], raw_cv = g_raw_cv_p50_us[klass];
  if (raw > 0.0) state.counters["x_raw_rtt"] = step_us / raw;
  if (raw_cv > 0.0) state.counters["x_raw_rtt_cv"] = step_us / raw_cv;
  const auto fanout = g_fanout_mean_us[klass].find(n);
  if (fanout != g_fanout_mean_us[klass].end()) {
    state.counters["x_fanout"] = step_us / fanout->second;
  }
}
BENCHMARK(LockstepStep)->ArgsProduct({{2, 8, 32}, {kNormal, kRoundRobin, kBatch}})->UseManualTime()->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

/// `SecureStep/N/S`: the lockstep step of `sextant run` (batch scheduling, the lockstep
/// default) plain (S = 0) against `run --secure` (S = 1, the run's own credentials: PKI-DH,
/// access control, AES-GCM-GMAC; docs/security.md), same formation as LockstepStep. Counters:
/// startup_s (launcher start to every agent matched, as LockstepStep), wall_s (the whole
/// `sextant run`, with the credentials made and removed when secure).
void SecureStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool secure = state.range(1) != 0;
  const FormationDir files("secure-bench", n, 1000);
  RunNumbers numbers;
  for (auto _ : state) {
    const std::string options = std::string(" --scheduling batch") + (secure ? " --secure" : "");
    if (!run_formation(state, files.dir(), files.scenario(), n, options, numbers)) return;
  }
  state.counters["startup_s"] = numbers.startup_s;
  state.counters["exchange_us"] = numbers.exchange_us;
  state.counters["wall_s"] = numbers.wall_s;
}
BENCHMARK(SecureStep)->ArgsProduct({{2, 8, 32}, {0, 1}})->UseManualTime()->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

/// The pids of the agent processes of the run on `domain` (basename sextant-agent, --domain D).
std::vector<pid_t> agent_processes(int domain) {
  std::vector<pid_t> pids;
  const std::string wanted = std::to_string(domain);
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(entry.path() / "cmdline");
    std::vector<std::string> argv;
    for (std::string arg; std::getline(in, arg, '\0');) argv.push_back(arg);
    if (argv.empty() || std::filesystem::path(argv[0]).filename() != "sextant-agent") continue;
    for (size_t k = 0; k + 1 < argv.size(); ++k) {
      if (argv[k] == "--domain" && argv[k + 1] == wanted) pids.push_back(std::stoi(name));
    }
  }
  return pids;
}

/// `ScaleStep/N/D`: `sextant run` of the benchmark formation with N agents, lockstep, 300
/// steps, the launcher's own choices (scheduling auto: batch) and discovery D (0 `--discovery
/// simple`, 1 `--discovery server`, 2 the default: auto discovery and topics, 3 `--discovery
/// server --topics shared`, the default of 64 and 128 agents before per-agent topics). Counters: startup_s (as LockstepStep) and x_startup (against the bare
/// start-up of RawFanOut/N/batch), us_per_agent (the step / N), x_fanout (the step against
/// the bare fan-out of the same N), pss_mb and pss_max_mb (the mean and the largest PSS of an
/// agent process, the largest mean sampled every 250 ms while all N run), threads (per agent
/// process).
void ScaleStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int discovery = static_cast<int>(state.range(1));
  const FormationDir files("scale-bench", n, 300);
  const char* option = discovery == 0   ? " --discovery simple"
                       : discovery == 1 ? " --discovery server"
                       : discovery == 3 ? " --discovery server --topics shared"
                                        : "";
  Footprints peak;
  std::atomic<bool> running{true};
  std::thread sampler([&] {
    while (running) {
      const Footprints now = footprints(agent_processes(bench_domain() + 1));
      if (now.processes == n && now.mean_pss_mb > peak.mean_pss_mb) peak = now;
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
  });
  RunNumbers numbers;
  bool ran = true;
  for (auto _ : state) {
    if (!run_formation(state, files.dir(), files.scenario(), n, option, numbers)) ran = false;
  }
  running = false;
  sampler.join();
  if (ran) {
    state.counters["startup_s"] = numbers.startup_s;
    state.counters["us_per_agent"] = numbers.step_us / n;
    state.counters["pss_mb"] = peak.mean_pss_mb;
    state.counters["pss_max_mb"] = peak.max_pss_mb;
    state.counters["threads"] = peak.mean_threads;
    const auto fanout = g_fanout_mean_us[kBatch].find(n);
    if (fanout != g_fanout_mean_us[kBatch].end()) {
      state.counters["x_fanout"] = numbers.step_us / fanout->second;
    }
    // Medians: the floor's rounds after 200 of warm-up, the run's exchanges (a short run's
    // first rounds are slower and weigh in its mean step).
    state.counters["p50_us_per_agent"] = numbers.exchange_p50_us / n;
    const auto median = g_fanout_p50_us.find(n);
    if (median != g_fanout_p50_us.end() && median->second > 0.0) {
      state.counters["x_fanout_p50"] = numbers.exchange_p50_us / median->second;
    }
    const auto bare = g_fanout_startup_s.find(n);
    if (bare != g_fanout_startup_s.end() && bare->second > 0.0) {
      state.counters["x_startup"] = numbers.startup_s / bare->second;
    }
  }
}
// Where auto switches (above 32): simple and server, each on a topic per agent, and the server
// on the shared topics; 256 with the default alone (its start-up takes a minute on 2 cores).
BENCHMARK(ScaleStep)->Args({8, 2})->Args({32, 2})
    ->ArgsProduct({{64, 128}, {0, 1, 3}})->Args({256, 2})->UseManualTime()->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  // Our one option, taken out before Google Benchmark sees the rest.
  int kept = 1;
  for (int k = 1; k < argc; ++k) {
    if (std::strncmp(argv[k], "--domain=", 9) == 0) {
      g_domain = std::atoi(argv[k] + 9);
    } else {
      argv[kept++] = argv[k];
    }
  }
  argc = kept;
  if (argc > 2 && std::strcmp(argv[1], "--pong") == 0) {
    return pong_main(std::atoi(argv[2]), argc > 3 && std::strcmp(argv[3], "client") == 0);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
