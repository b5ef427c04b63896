// The bare Fast DDS floors as benchmarks of their own (dds_bench.h):
//   RawRoundTrip/M/S  a Sensing sample out and a Command back between two processes, with the
//                     runtime's QoS and profile (SHM), listener callbacks; M = 0: the main
//                     thread waits on a condition variable for each answer, M = 1: the next
//                     ping goes out from the listener that received the answer.
//   RawFanOut/N/S     one lockstep round in bare Fast DDS with N echo processes: no law, no
//                     validation, no integration, no recording. The floor of a lockstep step.
// S, the last argument: the scheduling of every process involved (0 SCHED_OTHER, 1 SCHED_RR
// priority 1, 2 SCHED_BATCH).
#include "dds_bench.h"

namespace dds_bench {
namespace {

void RawRoundTrip(benchmark::State& state) {
  const bool driven = state.range(0) == 1;
  SchedulingScope scheduling(state, static_cast<int>(state.range(1)));
  if (state.error_occurred()) return;
  RoundTrip rtt;
  for (auto _ : state) {
    rtt = measure_round_trip(driven);
    if (!rtt.ok) {
      state.SkipWithError(rtt.error.c_str());
      return;
    }
    state.SetIterationTime(rtt.p50_us * 1e-6);
  }
  state.counters["p50_us"] = rtt.p50_us;
  state.counters["p90_us"] = rtt.p90_us;
  state.counters["p99_us"] = rtt.p99_us;
}
BENCHMARK(RawRoundTrip)
    ->ArgsProduct({{0, 1}, {kNormal, kRoundRobin, kBatch}})
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

void RawFanOut(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  SchedulingScope scheduling(state, static_cast<int>(state.range(1)));
  if (state.error_occurred()) return;
  FanOut fanout;
  for (auto _ : state) {
    fanout = measure_fanout(n);
    if (!fanout.ok) {
      state.SkipWithError(fanout.error.c_str());
      return;
    }
    state.SetIterationTime(fanout.mean_us * 1e-6);
  }
  state.counters["startup_s"] = fanout.startup_s;
  state.counters["mean_us"] = fanout.mean_us;
  state.counters["us_per_echo"] = fanout.mean_us / n;
  state.counters["p50_us"] = fanout.p50_us;
  state.counters["p90_us"] = fanout.p90_us;
  state.counters["resent"] = static_cast<double>(fanout.resent);
  state.counters["pss_mb"] = fanout.echoes.mean_pss_mb;  // per echo process, once matched
  state.counters["threads"] = fanout.echoes.mean_threads;
}
BENCHMARK(RawFanOut)
    ->ArgsProduct({{2, 8, 32}, {kNormal, kRoundRobin, kBatch}})
    ->ArgsProduct({{64, 128, 256}, {kBatch}})
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace dds_bench
