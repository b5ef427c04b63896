#pragma once
// The parts every family of dds_bench shares (docs/performance.md, "Distributed runtime"): the
// echo processes, the two bare Fast DDS floors (a round trip and a fan-out of N), the footprint
// of a process, and `sextant run` of the benchmark formation. A benchmark that reports a ratio
// measures both sides itself, through these functions: nothing is handed from one benchmark to
// another.

#include <benchmark/benchmark.h>
#include <sys/types.h>

#include <string>
#include <vector>

namespace dds_bench {

/// --domain=D of this program: the floors' domain; the `sextant run` rows use D + 1.
int bench_domain();
void set_bench_domain(int domain);

/// The echo side (this program re-executed with --pong INDEX simple|client): answers every
/// ping with a Command straight from the listener callback, as an agent answers (without the
/// law and the validation). INDEX < 0: the one echo of a round trip (topic bench/ping),
/// otherwise echo INDEX of a fan-out (topic bench/ping/INDEX); `client`: a client of the
/// measuring side's discovery server.
int pong_main(int index, bool client);

// Scheduling classes of the last benchmark argument: SCHED_OTHER, SCHED_RR priority 1,
// SCHED_BATCH.
constexpr int kNormal = 0, kRoundRobin = 1, kBatch = 2;

/// The calling thread runs scheduling class `klass` while in scope; threads and processes
/// started meanwhile inherit it. A class not permitted marks the benchmark skipped.
class SchedulingScope {
 public:
  SchedulingScope(benchmark::State& state, int klass);
  ~SchedulingScope();
  SchedulingScope(const SchedulingScope&) = delete;
  SchedulingScope& operator=(const SchedulingScope&) = delete;

 private:
  bool active_ = false;
};

/// What one process of a run holds: its proportional set size (Pss of /proc/PID/smaps_rollup)
/// and its threads; mean and largest over several processes (those still there).
struct Footprints {
  double mean_pss_mb = 0.0, max_pss_mb = 0.0, mean_threads = 0.0;
  int processes = 0;
};
Footprints footprints(const std::vector<pid_t>& pids);

/// The bare round trip: a Sensing sample out and a Command back between this process and one
/// echo, with the runtime's QoS and profile. `driven`: the next ping goes out from the listener
/// that received the answer (the driven lockstep world); otherwise the main thread waits on a
/// condition variable for each answer. `warm` rounds, then `measured`.
struct RoundTrip {
  bool ok = false;
  std::string error;
  double p50_us = 0.0, p90_us = 0.0, p99_us = 0.0;
};
RoundTrip measure_round_trip(bool driven, int warm = 200, int measured = 5000);

/// One lockstep round in bare Fast DDS: N Sensing writes (a topic per echo), the N Commands
/// back on one topic, the next round written from the listener that received the last of them;
/// a round stuck for 10 ms is written again to the silent echoes (the world's resend). Above 32
/// echoes the measuring side is their discovery server, as `sextant run --discovery auto`.
struct FanOut {
  bool ok = false;
  std::string error;
  double mean_us = 0.0, p50_us = 0.0, p90_us = 0.0;
  double startup_s = 0.0;  // first fork until every echo matched both ways
  long resent = 0;
  Footprints echoes;  // once matched
};
FanOut measure_fanout(int n, int warm = 200, int measured = 2000);

/// The benchmark formation: a bearing-rigid 3-D framework of n agents, vertex i >= 1 seeing up
/// to three predecessors, law (19), `steps` steps of dt = 0.01, as a scenario file in a
/// directory of this process in the temporary directory (removed with it).
class FormationDir {
 public:
  FormationDir(const std::string& name, int n, long steps);
  ~FormationDir();
  FormationDir(const FormationDir&) = delete;
  FormationDir& operator=(const FormationDir&) = delete;
  const std::string& dir() const { return dir_; }
  const std::string& scenario() const { return scenario_; }

 private:
  std::string dir_;
  std::string scenario_;
};

/// One `sextant run` of a formation with `options` on domain bench_domain() + 1, its numbers
/// from summary.json (wall_s: the whole command); false with a skip message when it fails.
struct RunNumbers {
  double step_us = 0.0, exchange_us = 0.0, exchange_p50_us = 0.0, startup_s = 0.0, wall_s = 0.0;
};
bool run_formation(benchmark::State& state, const FormationDir& files, int n,
                   const std::string& options, RunNumbers& numbers);

/// The pids of the agent processes of the run on `domain` (basename sextant-agent, --domain D).
std::vector<pid_t> agent_processes(int domain);

}  // namespace dds_bench
