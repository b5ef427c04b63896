// `sextant analyze` at scale: generic frameworks with n = 10^2 .. 10^5 agents in 2-D and 3-D.
// Agents sit on a jittered grid (offsets uniform in +-0.25 spacing) and sense their grid
// neighbours as a local sensor would: left, up and the up-left diagonal in a layer (a
// triangulated grid, rigid in 2-D), plus the agent below in 3-D (triangulated layers are rigid
// in 3-D too, Zhao & Zelazo Thm 7, and tied by the vertical edges). About 3n edges in 2-D, 4n
// in 3-D; generically infinitesimally bearing rigid.
//
//   BM_Analyze        the whole analysis (rank test by sparse QR, components by sparse QR of
//                     C_d U, lambda_{d+2} by inverse iteration), as `sextant analyze` runs it
//   BM_RankSparse     Zhao & Zelazo Thm 4 only: rank of the sparse R(p) by SuiteSparseQR
//   BM_ComponentsSparse / BM_ComponentsDense   Tron et al. Thm 10 + Cor 11, sparse QR vs SVD
//   BM_RankDense      numerical rank of the dense R(p) by SVD
//   BM_Certificate    the certificate of certificate.h alone (grid rows /0, Henneberg rows /1)
//   BM_ExactRank      the exact rank over F_p of exact_rank.h alone (Henneberg frameworks)
//   BM_AnalyzeHenneberg  the whole analysis of a random minimally rigid Henneberg framework
//                     (`sextant generate henneberg`, seed 1, half of the steps of type II): a
//                     random graph, so no small separators and sparse factorisations fill in
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "sextant/generate/frameworks.h"
#include "sextant/rigidity/certificate.h"
#include "sextant/rigidity/components.h"
#include "sextant/rigidity/exact_rank.h"
#include "sextant/rigidity/framework_analysis.h"
#include "sextant/rigidity/rigidity.h"
#include "sparse_rank.h"

namespace {

struct Framework {
  sextant::Graph graph;
  sextant::Configuration positions;
  sextant::Bearings bearings;
};

Framework generic_framework(int d, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  Framework f;
  f.positions.resize(d, n);
  // Agents fill a jittered grid of side s in row-major (and layer-major) order.
  const int s = d == 2 ? static_cast<int>(std::ceil(std::sqrt(n)))
                       : static_cast<int>(std::ceil(std::cbrt(n)));
  auto index = [&](int l, int r, int c) { return (l * s + r) * s + c; };
  std::vector<sextant::Edge> edges;
  for (int i = 0; i < n; ++i) {
    const int c = i % s;
    const int r = (i / s) % s;
    const int l = i / (s * s);
    f.positions(0, i) = c + jitter(rng);
    f.positions(1, i) = r + jitter(rng);
    if (d == 3) f.positions(2, i) = l + jitter(rng);
    if (c > 0) edges.push_back({index(l, r, c - 1), i});
    if (r > 0) edges.push_back({index(l, r - 1, c), i});
    if (c > 0 && r > 0) edges.push_back({index(l, r - 1, c - 1), i});
    if (l > 0) edges.push_back({index(l - 1, r, c), i});
  }
  f.graph = sextant::Graph(n, edges);
  f.bearings = sextant::bearings_of(f.graph, f.positions);
  return f;
}

// The last argument: 1 the analysis as `sextant analyze` runs it, 0 without the certificate of
// certificate.h (the algebraic path alone, as before it existed).
sextant::AnalysisOptions with_certificate(int64_t certificate) {
  sextant::AnalysisOptions options;
  options.certificate = certificate != 0;
  return options;
}

// `sextant analyze` of one framework per iteration (state.range(2): the certificate or not);
// skipped unless rigid with one component; counters: certified, lambda, lambda_upper, edges.
void analyze_each_iteration(benchmark::State& state, const sextant::Graph& graph,
                            const sextant::Configuration& positions,
                            const sextant::Bearings& bearings) {
  const sextant::AnalysisOptions options = with_certificate(state.range(2));
  for (auto _ : state) {
    const auto a = sextant::analyze_framework(graph, positions, bearings, options);
    if (!a.rigidity.infinitesimally_rigid || !a.components.rigid) state.SkipWithError("not rigid");
    benchmark::DoNotOptimize(a.rigidity.rigidity_eigenvalue);
    state.counters["certified"] = a.rigidity.rank_decided_by == "certificate";
    state.counters["exact"] = a.rigidity.rank_decided_by == "modular";
    state.counters["lambda"] = a.rigidity.rigidity_eigenvalue;
    state.counters["lambda_upper"] = a.rigidity.rigidity_eigenvalue_upper_bound;
  }
  state.counters["edges"] = graph.edge_count();
}

void BM_Analyze(benchmark::State& state) {
  const Framework f = generic_framework(static_cast<int>(state.range(0)),
                                        static_cast<int>(state.range(1)), 1);
  analyze_each_iteration(state, f.graph, f.positions, f.bearings);
}

void BM_AnalyzeHenneberg(benchmark::State& state) {
  std::mt19937_64 rng(1);
  const sextant::Formation f = sextant::henneberg_framework(
      rng, static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  analyze_each_iteration(state, f.graph, f.positions, f.bearings);
}

void BM_Certificate(benchmark::State& state) {
  const int d = static_cast<int>(state.range(0));
  const int n = static_cast<int>(state.range(1));
  std::mt19937_64 rng(1);
  const Framework f = state.range(2) == 0 ? generic_framework(d, n, 1) : [&] {
    const sextant::Formation h = sextant::henneberg_framework(rng, d, n);
    return Framework{h.graph, h.positions, h.bearings};
  }();
  sextant::RigidityCertificate c;
  for (auto _ : state) {
    c = sextant::certify_bearing_rigidity(f.graph, f.positions);
    benchmark::DoNotOptimize(c.rigid);
  }
  state.counters["rigid"] = c.rigid;
  state.counters["bodies"] = static_cast<double>(c.bodies.size());
  state.counters["largest"] = c.bodies.empty() ? 0.0 : static_cast<double>(c.bodies[0].size());
  state.counters["merges"] = c.body_merges;
  state.counters["margin"] = c.smallest_margin;
}

void BM_ExactRank(benchmark::State& state) {
  std::mt19937_64 rng(1);
  const sextant::Formation h = sextant::henneberg_framework(
      rng, static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  sextant::ExactRankOptions options;
  options.operation_limit = 1e12;
  sextant::ExactRankCertificate c;
  for (auto _ : state) {
    c = sextant::certify_rank_modular(h.graph, h.positions, options);
    benchmark::DoNotOptimize(c.rigid);
  }
  if (!c.rigid) state.SkipWithError(c.why.c_str());
  state.counters["order"] = c.order;
  state.counters["operations"] = c.operations;
}

void BM_RankSparse(benchmark::State& state) {
  const Framework f = generic_framework(static_cast<int>(state.range(0)),
                                        static_cast<int>(state.range(1)), 1);
  for (auto _ : state) {
    const int rank = sextant::sparse_rank(sextant::bearing_rigidity_matrix_sparse(f.graph, f.positions));
    if (rank != sextant::required_rank(f.positions.rows(), f.graph.agents())) {
      state.SkipWithError("rank");
    }
  }
}

void components(benchmark::State& state, sextant::ComponentOptions::Method method) {
  const Framework f = generic_framework(static_cast<int>(state.range(0)),
                                        static_cast<int>(state.range(1)), 1);
  sextant::ComponentOptions options;
  options.method = method;
  for (auto _ : state) {
    const auto a = sextant::analyze_components(f.graph, f.bearings, options);
    if (!a.rigid) state.SkipWithError("not rigid");
  }
}

void BM_ComponentsSparse(benchmark::State& state) {
  components(state, sextant::ComponentOptions::Method::kSparse);
}
void BM_ComponentsDense(benchmark::State& state) {
  components(state, sextant::ComponentOptions::Method::kDense);
}

void BM_RankDense(benchmark::State& state) {
  const Framework f = generic_framework(static_cast<int>(state.range(0)),
                                        static_cast<int>(state.range(1)), 1);
  for (auto _ : state) {
    const Eigen::MatrixXd R = sextant::bearing_rigidity_matrix(f.graph, f.positions);
    if (sextant::numerical_rank(R) != sextant::required_rank(f.positions.rows(), f.graph.agents())) {
      state.SkipWithError("rank");
    }
  }
}

void sizes(benchmark::internal::Benchmark* b, std::vector<int> ns) {
  for (int d : {2, 3}) {
    for (int n : ns) b->Args({d, n});
  }
  b->ArgNames({"d", "n"})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
}

}  // namespace

void sizes_with_certificate(benchmark::internal::Benchmark* b, std::vector<int> ns) {
  for (int d : {2, 3}) {
    for (int n : ns) {
      for (int certificate : {1, 0}) b->Args({d, n, certificate});
    }
  }
  b->ArgNames({"d", "n", "certificate"})
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->Iterations(1);
}

BENCHMARK(BM_Analyze)->Apply([](auto* b) {
  sizes_with_certificate(b, {100, 1000, 10000, 100000});
});
BENCHMARK(BM_AnalyzeHenneberg)->Apply([](auto* b) { sizes_with_certificate(b, {1000, 10000}); });
BENCHMARK(BM_Certificate)->Apply([](auto* b) {
  for (int d : {2, 3}) {
    for (int n : {1000, 10000, 100000}) {
      for (int kind : {0, 1}) b->Args({d, n, kind});
    }
  }
  b->ArgNames({"d", "n", "henneberg"})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
});
BENCHMARK(BM_ExactRank)->Apply([](auto* b) { sizes(b, {1000, 10000}); });
BENCHMARK(BM_RankSparse)->Apply([](auto* b) { sizes(b, {100, 1000, 10000, 100000}); });
BENCHMARK(BM_ComponentsSparse)->Apply([](auto* b) { sizes(b, {100, 1000, 10000, 100000}); });
BENCHMARK(BM_ComponentsDense)->Apply([](auto* b) { sizes(b, {100, 1000}); });
BENCHMARK(BM_RankDense)->Apply([](auto* b) { sizes(b, {100, 1000}); });

BENCHMARK_MAIN();
