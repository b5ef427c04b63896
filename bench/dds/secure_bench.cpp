// `sextant run --secure` against the same run plain, both in one benchmark (dds_bench.h):
//   SecureStep/N  the lockstep step of an N-agent run (batch scheduling, the lockstep default)
//                 plain, then under `--secure` (the run's own credentials: PKI-DH, access
//                 control, AES-GCM-GMAC; docs/security.md). The row's time is the secure step;
//                 counters: plain_us, x_plain (secure / plain step), startup_s and
//                 plain_startup_s (launcher start to every agent matched), wall_s (the whole
//                 secure `sextant run`, with its credentials made and removed).
#include "dds_bench.h"

namespace dds_bench {
namespace {

void SecureStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const FormationDir files("secure-bench", n, 1000);
  RunNumbers plain, secure;
  for (auto _ : state) {
    if (!run_formation(state, files, n, " --scheduling batch", plain)) return;
    if (!run_formation(state, files, n, " --scheduling batch --secure", secure)) return;
  }
  state.counters["plain_us"] = plain.step_us;
  state.counters["x_plain"] = secure.step_us / plain.step_us;
  state.counters["startup_s"] = secure.startup_s;
  state.counters["plain_startup_s"] = plain.startup_s;
  state.counters["exchange_us"] = secure.exchange_us;
  state.counters["wall_s"] = secure.wall_s;
}
BENCHMARK(SecureStep)
    ->Arg(2)
    ->Arg(8)
    ->Arg(32)
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace dds_bench
