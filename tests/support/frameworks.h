#pragma once
// Shared by the tests: seeded random frameworks, graphs and rotations (a local
// std::mt19937_64 is always passed in; docs/architecture.md, "Conventions"), the formation files of
// deploy/formations, and scenarios and controllers built in code.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "sextant/geometry/geometry.h"
#include "sextant/geometry/graph.h"
#include "sextant/model/record.h"
#include "sextant/rigidity/rigidity.h"
#include "sextant/formats/formation_text.h"
#include "sextant/formats/scenario_file.h"
#include "sextant/generate/frameworks.h"
#include "sextant/model/scenario.h"
#include "sextant/model/world.h"

namespace sextant::testing {

/// Exact equality of two matrices of the same size (gtest's EXPECT_EQ does not print Eigen
/// expressions well).
inline bool same(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

inline Configuration random_configuration(std::mt19937_64& rng, int d, int n,
                                          double spread = 1.0) {
  std::uniform_real_distribution<double> u(-spread, spread);
  Configuration p(d, n);
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < d; ++a) p(a, i) = u(rng);
  }
  return p;
}

inline Eigen::VectorXd random_unit(std::mt19937_64& rng, int d) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd x(d);
  for (int a = 0; a < d; ++a) x(a) = normal(rng);
  return x.normalized();
}

/// A connected graph: a random spanning tree plus `extra` random further edges.
inline Graph random_connected_graph(std::mt19937_64& rng, int n, int extra) {
  std::vector<Edge> edges;
  std::set<std::pair<int, int>> seen;
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  for (int k = 1; k < n; ++k) {
    std::uniform_int_distribution<int> pick(0, k - 1);
    const int i = order[pick(rng)], j = order[k];
    edges.push_back({i, j});
    seen.insert(std::minmax(i, j));
  }
  const int max_edges = n * (n - 1) / 2;
  std::uniform_int_distribution<int> any(0, n - 1);
  while (extra > 0 && static_cast<int>(seen.size()) < max_edges) {
    const int i = any(rng), j = any(rng);
    if (i == j || !seen.insert(std::minmax(i, j)).second) continue;
    // Random orientation: the theory holds for any orientation of the graph.
    if (any(rng) % 2 == 0) {
      edges.push_back({i, j});
    } else {
      edges.push_back({j, i});
    }
    --extra;
  }
  return Graph(n, std::move(edges));
}

/// A rotation of SO(d), d in {2, 3}, by an angle drawn uniformly from [0, max_angle].
inline Eigen::MatrixXd random_rotation(std::mt19937_64& rng, int d, double max_angle) {
  std::uniform_real_distribution<double> angle(0.0, max_angle);
  if (d == 2) {
    std::uniform_int_distribution<int> sign(0, 1);
    return so2_exp((sign(rng) ? 1.0 : -1.0) * angle(rng));
  }
  return so3_exp(angle(rng) * Eigen::Vector3d(random_unit(rng, 3)));
}

/// An infinitesimally bearing rigid target: random points (no two closer than 0.2) on a random
/// spanning tree, grown by random edges until the rank test of Thm 4 passes, plus `extra`
/// further random edges.
inline Formation random_rigid_formation(std::mt19937_64& rng, int d, int n, int extra) {
  Formation f;
  f.dimension = d;
  do {
    f.positions = random_configuration(rng, d, n);
  } while (min_pairwise_distance(f.positions) < 0.2);
  std::vector<Edge> edges = random_connected_graph(rng, n, 0).edges();
  std::set<std::pair<int, int>> seen;
  for (const Edge& e : edges) seen.insert(std::minmax(e.tail, e.head));
  std::uniform_int_distribution<int> any(0, n - 1);
  const auto add_edge = [&] {
    if (static_cast<int>(seen.size()) == n * (n - 1) / 2) return;
    for (;;) {
      const int i = any(rng), j = any(rng);
      if (i == j || !seen.insert(std::minmax(i, j)).second) continue;
      edges.push_back({i, j});
      return;
    }
  };
  while (!analyze_rigidity(Graph(n, edges), f.positions).infinitesimally_rigid) add_edge();
  for (int k = 0; k < extra; ++k) add_edge();
  f.graph = Graph(n, edges);
  f.bearings = bearings_of(f.graph, f.positions);
  f.source = "<test>";
  return f;
}

/// The scenario of a formation, with a start from `positions` and `orientations`.
inline Scenario make_scenario(const Formation& formation, Law law,
                              const Configuration& positions,
                              const std::vector<Eigen::MatrixXd>& orientations, double dt,
                              double duration, Integrator integrator = Integrator::kHold) {
  Scenario s;
  s.name = "test";
  s.path = "<test>";
  s.formation = formation;
  s.law = law;
  s.initial_positions = positions;
  s.initial_orientations = orientations;
  s.dt = dt;
  s.duration = duration;
  s.integrator = integrator;
  return s;
}

inline std::vector<Eigen::MatrixXd> identities(int d, int n) {
  return std::vector<Eigen::MatrixXd>(n, Eigen::MatrixXd::Identity(d, d));
}

/// A formation file of deploy/formations.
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
  std::bernoulli_distribution keep(density);
  RandomFramework f;
  f.positions = random_configuration(rng, d, n);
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

/// A random minimally infinitesimally bearing rigid framework in the plane: n >= 2 agents and
/// 2n - 3 edges grown by Henneberg steps at uniform random points of [-1, 1]^2, a type II step
/// with probability `type_two` (sextant/generate/frameworks.h, the one implementation). It may be
/// badly conditioned (lambda_{d+2} of Thm 11 near 0) when n is large.
inline Formation random_henneberg_framework(std::mt19937_64& rng, int n, double type_two = 0.5) {
  Formation f = henneberg_framework(rng, 2, n, type_two);
  f.source = "<test>";
  return f;
}

/// The formation file (docs/scenarios.md) of a formation given by positions, every number
/// with 17 significant digits so that it reads back to the same doubles.
inline std::string formation_yaml(const Formation& f) { return formation_text(f); }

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

/// One AgentController per agent of a scenario, as `sim` builds them.
inline std::vector<AgentController> controllers_of(const Scenario& s) {
  std::vector<AgentController> out;
  for (AgentSpec& spec : agent_specs(s)) out.emplace_back(std::move(spec));
  return out;
}

}  // namespace sextant::testing
