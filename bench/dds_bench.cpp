// Distributed runtime benchmarks (docs/performance.md, "Distributed runtime"), all in one run:
//   RawRoundTrip      one small sample out and one back between two processes over Fast DDS
//                     (listener callbacks, RELIABLE KEEP_LAST 1, loopback profile): the floor
//                     under a lockstep step, measured as the baseline.
//   LockstepStep/N    `sextant run` of an N-agent formation in lockstep: wall time per step
//                     (world publishes Sensing(k) -> every Command(k) back -> integrate),
//                     and the start-up time until every agent matched.
// The pong side of the round trip is this program re-executed with --pong.
#include <benchmark/benchmark.h>
#include <signal.h>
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
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include <sextant/msg/commandPubSubTypes.h>

#include "sextant/dds/endpoints.h"
#include "sextant/dds/participant.h"
#include "sextant/dds/qos.h"

namespace {

using sextant::Mode;
using sextant::msg::Command;
using sextant::msg::CommandPubSubType;
using Writer = sextant::dds::TopicWriter<Command, CommandPubSubType>;
using Reader = sextant::dds::TopicReader<Command, CommandPubSubType>;
namespace dds = sextant::dds;

int bench_domain() {
  const char* env = std::getenv("SEXTANT_BENCH_DOMAIN");
  return env ? std::atoi(env) : 150;
}

eprosima::fastdds::dds::DataWriterQos rtt_writer_qos() {
  auto qos = dds::writer_qos(dds::TopicKind::kSensing, Mode::kLockstep);  // RELIABLE, LAST 1
  return qos;
}
eprosima::fastdds::dds::DataReaderQos rtt_reader_qos() {
  return dds::reader_qos(dds::TopicKind::kSensing, Mode::kLockstep);
}

/// The echo process: every ping comes straight back from the listener callback.
int pong_main() {
  dds::ParticipantOptions options;
  options.domain = bench_domain();
  options.participant_id = 2;
  options.name = "dds_bench-pong";
  dds::Participant participant(options);
  Writer pong(participant, "bench/pong", rtt_writer_qos());
  std::atomic<bool> seen{false}, gone{false};
  Reader ping(
      participant, "bench/ping", rtt_reader_qos(),
      [&](const Command& c, const auto&) { pong.write(c); }, nullptr,
      [&](int count) {
        if (count > 0) seen = true;
        if (count == 0 && seen) gone = true;
      });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!gone && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return 0;
}

double g_raw_p50_us = 0.0;

void RawRoundTrip(benchmark::State& state) {
  const pid_t child = ::fork();
  if (child == 0) {
    ::execl("/proc/self/exe", "dds_bench", "--pong", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::vector<double> rtts;
  {
    dds::ParticipantOptions options;
    options.domain = bench_domain();
    options.participant_id = 1;
    options.name = "dds_bench-ping";
    dds::Participant participant(options);
    std::mutex mutex;
    std::condition_variable answered;
    long last = -1;
    Reader pong(participant, "bench/pong", rtt_reader_qos(), [&](const Command& c, const auto&) {
      std::lock_guard<std::mutex> lock(mutex);
      last = static_cast<long>(c.step());
      answered.notify_one();
    });
    Writer ping(participant, "bench/ping", rtt_writer_qos());
    while (ping.matched() == 0 || pong.matched() == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    Command sample;
    sample.v_B({0.1, 0.2, 0.3});
    sample.w_B({0.4, 0.5, 0.6});
    long k = 0;
    auto round_trip = [&] {
      sample.step(++k);
      const auto t0 = std::chrono::steady_clock::now();
      ping.write(sample);
      std::unique_lock<std::mutex> lock(mutex);
      if (!answered.wait_for(lock, std::chrono::seconds(5), [&] { return last == k; })) {
        throw std::runtime_error("no pong within 5 s");
      }
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    for (int warm = 0; warm < 200; ++warm) round_trip();
    for (auto _ : state) {
      const double s = round_trip();
      state.SetIterationTime(s);
      rtts.push_back(s * 1e6);
    }
  }
  int status = 0;
  ::waitpid(child, &status, 0);  // the pong leaves when the ping participant is gone
  std::sort(rtts.begin(), rtts.end());
  g_raw_p50_us = rtts[rtts.size() / 2];
  state.counters["p50_us"] = g_raw_p50_us;
  state.counters["p90_us"] = rtts[rtts.size() * 9 / 10];
  state.counters["p99_us"] = rtts[rtts.size() * 99 / 100];
}
BENCHMARK(RawRoundTrip)->UseManualTime()->Iterations(5000)->Unit(benchmark::kMicrosecond);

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

void LockstepStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const long steps = 1000;
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("sextant-dds-bench-" + std::to_string(::getpid())))
          .string();
  std::filesystem::create_directories(dir);
  const std::string scenario = dir + "/formation-" + std::to_string(n) + ".yaml";
  std::ofstream(scenario) << formation_scenario(n, steps);
  double startup_s = 0.0, step_us = 0.0;
  for (auto _ : state) {
    const std::string out = dir + "/run-" + std::to_string(n);
    const std::string command = std::string("'") + SEXTANT_CLI + "' run '" + scenario +
                                "' --out '" + out + "' --quiet --no-plot --domain " +
                                std::to_string(bench_domain() + 1) + " > '" + dir +
                                "/run.log' 2>&1";
    if (std::system(command.c_str()) != 0) {
      state.SkipWithError(("sextant run failed; see " + dir + "/run.log").c_str());
      return;
    }
    std::ifstream in(out + "/summary.json");
    const nlohmann::json summary = nlohmann::json::parse(in);
    step_us = summary.at("step_wall_us").get<double>();
    startup_s = summary.at("startup_s").get<double>();
    state.SetIterationTime(step_us * 1e-6);
  }
  state.counters["startup_s"] = startup_s;
  if (g_raw_p50_us > 0.0) state.counters["x_raw_rtt"] = step_us / g_raw_p50_us;
  std::filesystem::remove_all(dir);
}
BENCHMARK(LockstepStep)->Arg(2)->Arg(8)->Arg(32)->UseManualTime()->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--pong") == 0) return pong_main();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
