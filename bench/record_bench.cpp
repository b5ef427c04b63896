// The cost of recording run.mcap (docs/performance.md, "Recording"), beside the step it records,
// measured in the same run:
//   BM_SimStep/n               one step of the reference simulator (the baseline)
//   BM_RecorderRow/n/m         RunRecorder::observe of a step on the caller's thread: the CSV
//                              rows (m = 0, --no-mcap) or the CSV rows and the copy handed to
//                              the recording thread (m = 1); the thread's work not included
//   BM_RecordingThreadRow/n    the recording thread's work per row: encode /formation,
//                              /agents, /errors and write them into the MCAP writer (zstd,
//                              CRC), i.e. the CPU a row costs off the critical path
//   BM_EncodeRow/n, BM_CompressChunk, BM_Crc32  its parts
//   BM_SimRecordedStep/n/m     a step of `sim` with its recorder, m = 0 --no-mcap, m = 1 with
//                              run.mcap (its thread on the other core): the step time the
//                              user sees, both in one run
#include <benchmark/benchmark.h>
#include <Eigen/Geometry>
#include <unistd.h>
#include <zstd.h>

#include <filesystem>
#include <random>

#include "sextant/geometry/geometry.h"
#include "sextant/model/record.h"
#include "sextant/model/simulator.h"
#include "sextant/record/channels.h"
#include "sextant/record/mcap_writer.h"

namespace sextant {
namespace {

namespace fs = std::filesystem;

/// A rigid 3-D formation of n agents (each agent sees up to three earlier ones: a Henneberg
/// construction as `sextant generate henneberg` makes), law (19), random start and attitudes.
Scenario make_scenario(int n, int steps) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  Scenario s;
  s.name = "record-bench";
  s.path = "record-bench.yaml";  // named in summary.json
  s.formation.dimension = 3;
  s.formation.positions = Configuration::NullaryExpr(3, n, [&] { return normal(rng); });
  std::vector<Edge> edges;
  for (int i = 1; i < n; ++i) {
    for (int k = 1; k <= std::min(i, 3); ++k) edges.push_back({i - k, i});
  }
  s.formation.graph = Graph(n, edges);
  s.formation.bearings = bearings_of(s.formation.graph, s.formation.positions);
  s.law = Law::kFrameless;
  s.initial_positions = 2.0 * Configuration::NullaryExpr(3, n, [&] { return normal(rng); });
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d::NullaryExpr([&] { return normal(rng); }).normalized();
    s.initial_orientations.push_back(
        Eigen::AngleAxisd(0.8 * normal(rng), axis).toRotationMatrix());
  }
  s.dt = 0.01;
  s.duration = steps * s.dt;
  s.record_every = 1;
  return s;
}

fs::path bench_dir() {
  const fs::path dir = fs::temp_directory_path() / ("sextant-record-bench-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

void BM_SimStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scenario scenario = make_scenario(n, 1 << 30);
  StepLoop loop(scenario, nullptr, {});
  ControllerCommands controllers(scenario, loop);
  std::vector<Twist> commands;
  loop.begin();
  for (auto _ : state) {
    controllers.commands(loop.round(), commands);
    loop.complete(commands);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimStep)->Arg(8)->Arg(256)->Unit(benchmark::kMicrosecond);

void BM_RecorderRow(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scenario scenario = make_scenario(n, 1 << 30);
  const WorldModel world(scenario);
  RecorderOptions options;
  options.mcap = state.range(1) != 0;
  const fs::path dir = bench_dir() / ("row-" + std::to_string(n) + "-" + std::to_string(options.mcap));
  {
    RunRecorder recorder(scenario, dir.string(), "sim", options);
    long step = 0;
    for (auto _ : state) {
      recorder.observe(step, step * scenario.dt, world.state(), false, 1.0);
      ++step;
    }
    recorder.finish(world.state(), step);  // after the timed loop: the thread's work not timed
  }
  fs::remove_all(dir);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RecorderRow)->Args({8, 0})->Args({8, 1})->Args({256, 0})->Args({256, 1})
    ->Unit(benchmark::kMicrosecond);

/// The rows of a real run: n agents moving under law (19), every step.
std::vector<record::Row> rows_of(int n, int count) {
  const Scenario scenario = make_scenario(n, count);
  std::vector<record::Row> rows;
  StepLoop loop(scenario, nullptr, {[&](long step, double t, const WorldState& s) {
                  record::Row row;
                  row.step = step;
                  row.t = t;
                  row.p_W = s.positions;
                  row.q_W_B.resize(4, n);
                  for (int i = 0; i < n; ++i) row.q_W_B.col(i) = quaternion_from_rotation(s.orientations[i]);
                  row.bearing_error = row.sync_error = row.centroid_drift = 0.125;
                  row.centroid_W = s.positions.rowwise().mean();
                  row.scale = scale(s.positions);
                  rows.push_back(std::move(row));
                  return true;
                },
                nullptr, nullptr});
  ControllerCommands controllers(scenario, loop);
  run_loop(loop, controllers);
  return rows;
}

void BM_RecordingThreadRow(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scenario scenario = make_scenario(n, 64);
  const std::vector<record::Row> rows = rows_of(n, 64);
  const fs::path file = bench_dir() / ("thread-" + std::to_string(n) + ".mcap");
  std::size_t k = 0;
  {
    record::McapWriter writer(file.string());
    record::RunChannels channels(writer, run_info(scenario, "sim", false));
    for (auto _ : state) {
      channels.row(rows[k++ % rows.size()]);
    }
    state.counters["file_bytes_per_row"] =
        static_cast<double>(writer.bytes_written()) / static_cast<double>(k);
  }
  fs::remove(file);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RecordingThreadRow)->Arg(8)->Arg(256)->Unit(benchmark::kMicrosecond);

void BM_EncodeRow(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scenario scenario = make_scenario(n, 64);
  const std::vector<record::Row> rows = rows_of(n, 64);
  const record::RunInfo run = run_info(scenario, "sim", false);
  std::string formation, agents, errors;
  std::size_t k = 0, bytes = 0;
  for (auto _ : state) {
    const record::Row& row = rows[k++ % rows.size()];
    record::encode_formation(run, row, formation);
    record::encode_agents(row, agents);
    record::encode_errors(row, errors);
    bytes += formation.size() + agents.size() + errors.size();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
  state.counters["json_bytes_per_row"] = static_cast<double>(bytes) / static_cast<double>(k);
}
BENCHMARK(BM_EncodeRow)->Arg(8)->Arg(256)->Unit(benchmark::kMicrosecond);

/// 4 MiB of the JSON messages of rows, as a chunk holds them.
std::string chunk_of_rows(int n) {
  const Scenario scenario = make_scenario(n, 64);
  const std::vector<record::Row> rows = rows_of(n, 64);
  const record::RunInfo run = run_info(scenario, "sim", false);
  std::string chunk, message;
  for (std::size_t k = 0; chunk.size() < (4u << 20); ++k) {
    record::encode_formation(run, rows[k % rows.size()], message);
    chunk += message;
    record::encode_agents(rows[k % rows.size()], message);
    chunk += message;
  }
  return chunk;
}

void BM_CompressChunk(benchmark::State& state) {
  const std::string chunk = chunk_of_rows(256);
  std::string out(ZSTD_compressBound(chunk.size()), '\0');
  ZSTD_CCtx* context = ZSTD_createCCtx();
  std::size_t size = 0;
  for (auto _ : state) {
    size = ZSTD_compressCCtx(context, out.data(), out.size(), chunk.data(), chunk.size(),
                             static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(size);
  }
  ZSTD_freeCCtx(context);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * chunk.size()));
  state.counters["ratio"] = static_cast<double>(size) / static_cast<double>(chunk.size());
}
BENCHMARK(BM_CompressChunk)->Arg(-1)->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

void BM_SimRecordedStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scenario scenario = make_scenario(n, 1 << 30);
  RecorderOptions options;
  options.mcap = state.range(1) != 0;
  const fs::path dir = bench_dir() / ("sim-" + std::to_string(n) + "-" + std::to_string(options.mcap));
  {
    RunRecorder recorder(scenario, dir.string(), "sim", options);
    const StepLoop* running = nullptr;
    StepLoop loop(scenario, nullptr,
                  {[&](long step, double t, const WorldState& s) {
                     recorder.observe(step, t, s, false, running->min_distance());
                     return true;
                   },
                   nullptr, nullptr});
    running = &loop;
    ControllerCommands controllers(scenario, loop);
    std::vector<Twist> commands;
    loop.begin();
    for (auto _ : state) {
      controllers.commands(loop.round(), commands);
      loop.complete(commands);
    }
    // The rows still queued are part of the cost: finish() waits for the recording thread.
    recorder.finish(loop.world().state(), loop.steps_done());
  }
  fs::remove_all(dir);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimRecordedStep)->Args({256, 0})->Args({256, 1})->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

}  // namespace
}  // namespace sextant

BENCHMARK_MAIN();
