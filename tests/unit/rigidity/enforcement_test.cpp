// Rigidity enforcement (Tron et al. Sec. VII): Cor 12 for single cycles, Prop 13's equivalent
// cycle on Fig. 6, the 2-D count (edges added = rank deficiency), and the property that adding
// the suggested edges always gives an infinitesimally rigid framework (Zhao & Zelazo Thm 4).
#include "sextant/rigidity/enforcement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sextant/rigidity/components.h"
#include "support/frameworks.h"

namespace sextant {
namespace {

using testing::formation_file;
using testing::random_framework;

Graph with_edges(const Graph& g, const std::vector<Edge>& added) {
  std::vector<Edge> edges = g.edges();
  edges.insert(edges.end(), added.begin(), added.end());
  return Graph(g.agents(), edges);
}

bool infinitesimally_rigid(const Graph& g, const Configuration& p) {
  return numerical_rank(bearing_rigidity_matrix(g, p)) ==
         required_rank(static_cast<int>(p.rows()), g.agents());
}

// Prop 13 gain for one new edge, from the framework's own null space.
int gain(const Formation& f, int i, int j) {
  const ComponentAnalysis a = analyze_components(f.graph, f.bearings);
  const Eigen::MatrixXd Phi =
      scale_potentials(f.graph, f.bearings, a.null_basis(f.graph.edge_count()));
  const Eigen::VectorXd u = (f.positions.col(j) - f.positions.col(i)).normalized();
  return cycle_gain(cycle_constraint_matrix(Phi, f.dimension, i, j, u));
}

TEST(Enforcement, Corollary12SingleCycles) {
  // A cycle of m edges in d dimensions is rigid iff m <= d + 1 (m >= 3, generic positions).
  std::mt19937_64 rng(51);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int d = 2; d <= 3; ++d) {
    for (int m = 3; m <= 8; ++m) {
      std::vector<Edge> edges;
      for (int k = 0; k < m; ++k) edges.push_back({k, (k + 1) % m});
      const Graph g(m, edges);
      Configuration p(d, m);
      for (int i = 0; i < p.size(); ++i) p.data()[i] = uniform(rng);
      const ComponentAnalysis a = analyze_components(g, bearings_of(g, p));
      EXPECT_EQ(a.rigid, m <= d + 1) << d << " " << m;
      EXPECT_EQ(infinitesimally_rigid(g, p), m <= d + 1);
      // M is d x m of rank d: k_L = m - d.
      EXPECT_EQ(a.null_dimension, std::max(1, m - d));
    }
  }
}

TEST(Enforcement, Fig6SameTopologyDifferentRigidity) {
  const Formation generic = formation_file("fig6_bowtie.yaml");
  const Formation aligned = formation_file("fig6_bowtie_aligned.yaml");
  // Both have k_L = 2; edge [0, 3] closes a cycle whose M_cycle has rank 2 in the generic
  // placement (gain 1: rigid) and rank 1 when agents 0, 1, 3 are collinear (gain 0).
  EXPECT_EQ(gain(generic, 0, 3), 1);
  EXPECT_EQ(gain(aligned, 0, 3), 0);
  EXPECT_TRUE(infinitesimally_rigid(with_edges(generic.graph, {{0, 3}}), generic.positions));
  EXPECT_FALSE(infinitesimally_rigid(with_edges(aligned.graph, {{0, 3}}), aligned.positions));
  EXPECT_EQ(gain(aligned, 2, 3), 1);
  EXPECT_TRUE(infinitesimally_rigid(with_edges(aligned.graph, {{2, 3}}), aligned.positions));
  // Prop 13 and the rank test agree on every non-edge.
  for (const Formation* f : {&generic, &aligned}) {
    for (int i = 0; i < 5; ++i) {
      for (int j = i + 1; j < 5; ++j) {
        if (f->graph.find_edge(i, j) >= 0) continue;
        EXPECT_EQ(gain(*f, i, j) == 1,
                  infinitesimally_rigid(with_edges(f->graph, {{i, j}}), f->positions))
            << i << " " << j;
      }
    }
  }
}

TEST(Enforcement, PaperFiguresBecomeRigid) {
  for (const char* name :
       {"fig2_trapezoid.yaml", "fig4a_parallel_links.yaml", "fig5_square_2d.yaml",
        "fig5_pentagon_3d.yaml", "fig6_bowtie_aligned.yaml", "fig7_loop.yaml",
        "fig7_tree_of_cliques.yaml", "fig7_two_cliques_one_edge.yaml",
        "fig7_two_cliques_three_parallel_3d.yaml", "fig7_near_cliques_shared_vertex.yaml"}) {
    const Formation f = formation_file(name);
    const Enforcement e = suggest_edges(f.graph, f.positions);
    EXPECT_TRUE(e.rigid) << name;
    EXPECT_TRUE(infinitesimally_rigid(with_edges(f.graph, e.added), f.positions)) << name;
    EXPECT_GE(static_cast<int>(e.added.size()), e.lower_bound) << name;
    if (f.dimension == 2) {
      EXPECT_EQ(static_cast<int>(e.added.size()), e.rank_deficiency) << name;
    }
    for (const Edge& added : e.added) EXPECT_LT(f.graph.find_edge(added.tail, added.head), 0);
  }
}

TEST(Enforcement, SuggestedEdgesAlwaysMakeRandomFrameworksRigid) {
  std::mt19937_64 rng(52);
  int flexible = 0;
  int disconnected = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int d = 2 + trial % 2;
    const int n = 3 + trial % 9;
    const auto f = random_framework(rng, d, n, 0.15 + 0.1 * (trial % 4));
    const Enforcement e = suggest_edges(f.graph, f.positions);
    const Graph completed = with_edges(f.graph, e.added);
    ASSERT_TRUE(e.rigid) << trial;
    EXPECT_TRUE(infinitesimally_rigid(completed, f.positions)) << trial;
    const int deficiency =
        required_rank(d, n) - numerical_rank(bearing_rigidity_matrix(f.graph, f.positions));
    EXPECT_EQ(e.rank_deficiency, deficiency) << trial;
    // Every edge raises rank R by at most d - 1; in 2-D the greedy meets that bound.
    EXPECT_GE(static_cast<int>(e.added.size()) * (d - 1), deficiency) << trial;
    if (d == 2) {
      EXPECT_EQ(static_cast<int>(e.added.size()), deficiency) << trial;
    }
    EXPECT_EQ(e.bridges, f.graph.component_count() - 1);
    flexible += deficiency > 0;
    disconnected += f.graph.component_count() > 1;
  }
  // The sample covers flexible and disconnected graphs.
  EXPECT_GT(flexible, 50);
  EXPECT_GT(disconnected, 10);
}

TEST(Enforcement, RigidFrameworkNeedsNothing) {
  const Formation f = formation_file("square_diagonal_2d.yaml");
  const Enforcement e = suggest_edges(f.graph, f.positions);
  EXPECT_TRUE(e.rigid);
  EXPECT_TRUE(e.added.empty());
  EXPECT_EQ(e.rank_deficiency, 0);
}

TEST(Enforcement, CollinearAgentsCannotBeMadeRigid) {
  // All agents on one line: every bearing is +-e_x, and no new edge adds rank.
  const Graph g(4, {{0, 1}, {1, 2}, {2, 3}});
  Configuration p(2, 4);
  p << 0, 1, 2.5, 4, 0, 0, 0, 0;
  const Enforcement e = suggest_edges(g, p);
  EXPECT_FALSE(e.rigid);
  // Nothing is suggested (an edge that adds no rank is not an edge to add), and what is
  // missing is still reported: rank 3 of the 5 required, so two edges at least.
  EXPECT_TRUE(e.added.empty());
  EXPECT_EQ(e.rank_deficiency, 2);
  EXPECT_EQ(e.lower_bound, 2);
  EXPECT_EQ(e.initial_components, 1);
}

}  // namespace
}  // namespace sextant
