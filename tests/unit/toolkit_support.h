#pragma once
// Helpers for the rigidity-toolkit tests (cycles, components, enforcement, localization): the
// formation files of deploy/formations and seeded random frameworks with removed edges.

#include <Eigen/Core>
#include <algorithm>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "sextant/core/graph.h"
#include "sextant/core/rigidity.h"
#include "sextant/core/scenario.h"

namespace sextant::toolkit_testing {

inline Formation formation_file(const std::string& name) {
  return load_formation(std::string(SEXTANT_SOURCE_DIR) + "/deploy/formations/" + name);
}

/// Agents at uniform random positions in [-1, 1]^d; each agent keeps every other one with
/// probability `density` (so edges are removed at random and the graph may be flexible or
/// disconnected).
struct RandomFramework {
  Graph graph;
  Configuration positions;
  Bearings bearings;
};

inline RandomFramework random_framework(std::mt19937_64& rng, int d, int n, double density) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::bernoulli_distribution keep(density);
  RandomFramework f;
  f.positions.resize(d, n);
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < d; ++a) f.positions(a, i) = uniform(rng);
  }
  std::vector<Edge> edges;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (keep(rng)) edges.push_back(std::bernoulli_distribution(0.5)(rng) ? Edge{i, j} : Edge{j, i});
    }
  }
  std::shuffle(edges.begin(), edges.end(), rng);
  f.graph = Graph(n, edges);
  f.bearings = bearings_of(f.graph, f.positions);
  return f;
}

/// Sets of edge indices as a set of sets (order-free comparison).
inline std::set<std::vector<int>> as_set(const std::vector<std::vector<int>>& sets) {
  std::set<std::vector<int>> out;
  for (auto s : sets) {
    std::sort(s.begin(), s.end());
    out.insert(s);
  }
  return out;
}

inline std::vector<int> range(int from, int to) {  // [from, to]
  std::vector<int> v;
  for (int k = from; k <= to; ++k) v.push_back(k);
  return v;
}

}  // namespace sextant::toolkit_testing
