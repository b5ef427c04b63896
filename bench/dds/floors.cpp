// The two bare Fast DDS floors of dds_bench and their echo processes (dds_bench.h).
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include <sextant/msg/commandPubSubTypes.h>
#include <sextant/msg/sensingPubSubTypes.h>

#include "dds_bench.h"
#include "sextant/dds/endpoints.h"
#include "sextant/dds/participant.h"
#include "sextant/dds/qos.h"

namespace dds_bench {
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

int g_domain = 70;  // clear of the tests' domains (39-72 are theirs, 70 is this program's)

// The exchange uses exactly what a lockstep round uses: the ping is a Sensing sample on the
// sensing QoS (sextant::dds::writer_qos / reader_qos, docs/runtime.md), shaped as in the
// benchmark formation (three neighbours, d = 3: 3 + 9 doubles each), the pong a Command on the
// command QoS, both over the loopback profile (data sharing).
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

std::string ping_topic(int index) {
  return index < 0 ? std::string("bench/ping") : "bench/ping/" + std::to_string(index);
}

volatile sig_atomic_t g_pong_stop = 0;  // SIGTERM to an echo: leave as if the pinger had gone

/// Starts echo process `index` (this program with --pong).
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

std::optional<std::pair<double, int>> footprint(pid_t pid) {
  std::ifstream smaps("/proc/" + std::to_string(pid) + "/smaps_rollup");
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  double pss_mb = 0.0;
  int threads = 0;
  bool pss = false, counted = false;
  for (std::string line; std::getline(smaps, line);) {
    if (line.rfind("Pss:", 0) == 0) {
      pss_mb = std::stod(line.substr(4)) / 1024.0;  // kB
      pss = true;
    }
  }
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("Threads:", 0) == 0) {
      threads = std::stoi(line.substr(8));
      counted = true;
    }
  }
  if (!pss || !counted) return std::nullopt;
  return std::make_pair(pss_mb, threads);
}

}  // namespace

int bench_domain() { return g_domain; }
void set_bench_domain(int domain) { g_domain = domain; }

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

SchedulingScope::SchedulingScope(benchmark::State& state, int klass) {
  if (klass == kNormal) return;
  sched_param p{};
  p.sched_priority = klass == kRoundRobin ? 1 : 0;
  if (::sched_setscheduler(0, klass == kRoundRobin ? SCHED_RR : SCHED_BATCH, &p) != 0) {
    state.SkipWithError("SCHED_RR not permitted (needs root, CAP_SYS_NICE or RLIMIT_RTPRIO)");
    return;
  }
  active_ = true;
}

SchedulingScope::~SchedulingScope() {
  if (!active_) return;
  sched_param p{};
  ::sched_setscheduler(0, SCHED_OTHER, &p);
}

Footprints footprints(const std::vector<pid_t>& pids) {
  Footprints all;
  for (pid_t pid : pids) {
    const auto f = footprint(pid);
    if (!f) continue;
    ++all.processes;
    all.mean_pss_mb += f->first;
    all.max_pss_mb = std::max(all.max_pss_mb, f->first);
    all.mean_threads += f->second;
  }
  if (all.processes > 0) {
    all.mean_pss_mb /= all.processes;
    all.mean_threads /= all.processes;
  }
  return all;
}

RoundTrip measure_round_trip(bool driven, int warm, int measured) {
  const int total = warm + measured;
  RoundTrip result;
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
    bool stalled = false;
    if (driven) {
      send(1);
      std::unique_lock<std::mutex> lock(mutex);
      stalled = !answered.wait_for(lock, std::chrono::seconds(60), [&] { return last == total; });
    } else {
      for (long k = 1; k <= total && !stalled; ++k) {
        send(k);
        std::unique_lock<std::mutex> lock(mutex);
        stalled = !answered.wait_for(lock, std::chrono::seconds(5), [&] { return last == k; });
      }
    }
    ping.reset();
    if (stalled) {
      result.error = "round trips stalled";
    } else {
      rtts.assign(all.begin() + 1 + warm, all.end());
    }
  }
  int status = 0;
  ::waitpid(child, &status, 0);  // the pong leaves when the ping participant is gone
  if (rtts.empty()) return result;
  std::sort(rtts.begin(), rtts.end());
  result.ok = true;
  result.p50_us = rtts[rtts.size() / 2] * 1e6;
  result.p90_us = rtts[rtts.size() * 9 / 10] * 1e6;
  result.p99_us = rtts[rtts.size() * 99 / 100] * 1e6;
  return result;
}

FanOut measure_fanout(int n, int warm, int measured) {
  const int total = warm + measured;
  FanOut result;
  std::vector<pid_t> children;
  const auto spawned = Clock::now();
  const bool server = n > 32;  // as `sextant run --discovery auto` chooses
  for (int i = 0; i < n; ++i) children.push_back(spawn_echo(i, server));
  std::vector<double> rounds;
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
    double typical_s = 0.0;  // exponential mean (weight 1/8) of the rounds, as LockstepRound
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
                      typical_s = typical_s == 0.0 ? all[k] : typical_s + (all[k] - typical_s) / 8;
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
    bool matched = true;
    while (!all_matched()) {
      if (Clock::now() > match_deadline) {
        result.error = "echo processes not matched within 300 s";
        matched = false;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    result.startup_s = std::chrono::duration<double>(Clock::now() - spawned).count();
    if (matched) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // discovery settles
      result.echoes = footprints(children);
      std::unique_lock<std::mutex> lock(mutex);
      send(1);
      // Best effort, as the runtime: a round that has not moved for its resend period is
      // written again to the echoes that have not answered it. The period is the world's
      // (LockstepRound::resend_period): 10 ms, or three typical rounds when that is longer.
      const auto deadline = Clock::now() + std::chrono::seconds(120);
      long seen = round;
      while (!done && Clock::now() < deadline) {
        const auto period = std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double>(std::max(0.010, 3.0 * typical_s)));
        if (finished.wait_for(lock, period, [&] { return done; })) break;
        if (round != seen) {
          seen = round;
          continue;
        }
        for (int i = 0; i < n; ++i) {
          if (answered[i] != round) {
            pings[i]->write(samples[i]);
            ++result.resent;
          }
        }
      }
      if (!done) result.error = "fan-out rounds stalled for 120 s";
      round = -1;  // late answers are ignored from now on
    }
    pings.clear();
    if (done) rounds.assign(all.begin() + 1 + warm, all.end());
  } catch (const std::exception& e) {
    // E.g. the discovery server's port still held: the echoes are told to leave (they would
    // wait for a pinger that never comes).
    for (pid_t child : children) ::kill(child, SIGTERM);
    result.error = e.what();
  }
  for (pid_t child : children) {
    int status = 0;
    ::waitpid(child, &status, 0);  // each echo leaves when the fan-out participant is gone
  }
  if (rounds.empty()) return result;
  std::sort(rounds.begin(), rounds.end());
  result.ok = true;
  for (double r : rounds) result.mean_us += r * 1e6 / static_cast<double>(rounds.size());
  result.p50_us = rounds[rounds.size() / 2] * 1e6;
  result.p90_us = rounds[rounds.size() * 9 / 10] * 1e6;
  return result;
}

}  // namespace dds_bench
