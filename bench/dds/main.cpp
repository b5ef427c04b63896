// dds_bench: the distributed runtime's benchmarks (docs/performance.md, "Distributed runtime"),
// one family a file: raw_bench.cpp (the bare Fast DDS floors), lockstep_bench.cpp (`sextant
// run` in lockstep against its floors), secure_bench.cpp (`run --secure` against plain). The
// echo side of the floors is this program re-executed with --pong.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>

#include "dds_bench.h"

int main(int argc, char** argv) {
  // Our one option, taken out before Google Benchmark sees the rest.
  int kept = 1;
  for (int k = 1; k < argc; ++k) {
    if (std::strncmp(argv[k], "--domain=", 9) == 0) {
      dds_bench::set_bench_domain(std::atoi(argv[k] + 9));
    } else {
      argv[kept++] = argv[k];
    }
  }
  argc = kept;
  if (argc > 2 && std::strcmp(argv[1], "--pong") == 0) {
    return dds_bench::pong_main(std::atoi(argv[2]),
                                argc > 3 && std::strcmp(argv[3], "client") == 0);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
