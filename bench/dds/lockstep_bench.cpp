// `sextant run` in lockstep against the floors of the same machine and middleware, each
// measured inside the same benchmark (dds_bench.h):
//   LockstepStep/N/S  an N-agent run (1000 steps, every step recorded) under scheduling S
//                     (`run --scheduling normal`, `--rt-priority 1`, `--scheduling batch`):
//                     the mean wall time per step (summary.json step_wall_us: Sensing(k) to
//                     every agent -> every Command(k) back -> integrate -> record), the
//                     exchange alone and the start-up; x_raw_rtt / x_raw_rtt_cv divide the
//                     step by the driven / cv round trip's p50, x_fanout by the bare fan-out
//                     of the same N, all three measured first in this benchmark under S.
//   ScaleStep/N/D     an N-agent run as a user types it (300 steps, the launcher's defaults;
//                     D = 0 --discovery simple, 1 --discovery server, 2 the default auto, 3
//                     --discovery server --topics shared) against the bare fan-out of N
//                     (batch), measured first in this benchmark: start-up (x_startup), step per
//                     agent (x_fanout: means, x_fanout_p50: medians), and the PSS and threads
//                     of every agent process, sampled while the run goes.
#include <atomic>
#include <chrono>
#include <thread>

#include "dds_bench.h"

namespace dds_bench {
namespace {

void LockstepStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int klass = static_cast<int>(state.range(1));
  const char* scheduling = klass == kRoundRobin ? " --rt-priority 1"
                           : klass == kBatch    ? " --scheduling batch"
                                                : " --scheduling normal";
  RoundTrip driven, waited;
  FanOut fanout;
  {
    // The floors under the run's own scheduling; the run's processes get theirs from the
    // launcher.
    SchedulingScope floors(state, klass);
    if (state.error_occurred()) return;
    driven = measure_round_trip(true);
    waited = measure_round_trip(false);
    fanout = measure_fanout(n);
  }
  const FormationDir files("dds-bench", n, 1000);
  RunNumbers numbers;
  for (auto _ : state) {
    if (!run_formation(state, files, n, scheduling, numbers)) return;
  }
  state.counters["startup_s"] = numbers.startup_s;
  state.counters["exchange_us"] = numbers.exchange_us;
  if (driven.ok) state.counters["x_raw_rtt"] = numbers.step_us / driven.p50_us;
  if (waited.ok) state.counters["x_raw_rtt_cv"] = numbers.step_us / waited.p50_us;
  if (fanout.ok) {
    state.counters["fanout_us"] = fanout.mean_us;
    state.counters["x_fanout"] = numbers.step_us / fanout.mean_us;
  }
}
BENCHMARK(LockstepStep)
    ->ArgsProduct({{2, 8, 32}, {kNormal, kRoundRobin, kBatch}})
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

void ScaleStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int discovery = static_cast<int>(state.range(1));
  FanOut fanout;
  {
    SchedulingScope floor(state, kBatch);  // the scheduling of a lockstep run by default
    if (state.error_occurred()) return;
    fanout = measure_fanout(n);
  }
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
    if (!run_formation(state, files, n, option, numbers)) ran = false;
  }
  running = false;
  sampler.join();
  if (!ran) return;
  state.counters["startup_s"] = numbers.startup_s;
  state.counters["us_per_agent"] = numbers.step_us / n;
  state.counters["p50_us_per_agent"] = numbers.exchange_p50_us / n;
  state.counters["pss_mb"] = peak.mean_pss_mb;
  state.counters["pss_max_mb"] = peak.max_pss_mb;
  state.counters["threads"] = peak.mean_threads;
  if (!fanout.ok) return;  // the run's numbers stand; the ratios need the floor
  state.counters["fanout_us_per_echo"] = fanout.mean_us / n;
  state.counters["fanout_startup_s"] = fanout.startup_s;
  state.counters["x_fanout"] = numbers.step_us / fanout.mean_us;
  // Medians: the floor's rounds after 200 of warm-up, the run's exchanges (a short run's
  // first rounds are slower and weigh in its mean step).
  if (fanout.p50_us > 0.0) state.counters["x_fanout_p50"] = numbers.exchange_p50_us / fanout.p50_us;
  if (fanout.startup_s > 0.0) state.counters["x_startup"] = numbers.startup_s / fanout.startup_s;
}
// Where auto switches (above 32): simple and server, each on a topic per agent, and the server
// on the shared topics; 256 with the default alone (its start-up takes a minute on 2 cores).
BENCHMARK(ScaleStep)
    ->Args({8, 2})
    ->Args({32, 2})
    ->ArgsProduct({{64, 128}, {0, 1, 3}})
    ->Args({256, 2})
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace dds_bench
