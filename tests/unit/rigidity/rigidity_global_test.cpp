// Global bearing rigidity (Zhao & Zelazo Thm 2, Thm 5) through rank R^K: rank R^K is the
// rank of R~^K itself (not of (R~^K)^T R~^K), the dense and the sparse analysis agree on nearly
// degenerate frameworks, and agents sharing a position (no bearing between them) are handled
// alike by both, with a non-congruent equivalent framework (Thm 1) whenever the verdict is
// "not globally rigid".
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <random>

#include "sextant/rigidity/rigidity.h"
#include "sparse_rank.h"
#include "support/frameworks.h"

namespace sextant {
namespace {

using testing::random_configuration;
using testing::random_rotation;

// The pairs of agents at distinct positions: the rows of R^K (a pair at one position has no
// bearing).
Graph distinct_pairs(const Configuration& p) {
  std::vector<Edge> pairs;
  for (int i = 0; i < p.cols(); ++i) {
    for (int j = i + 1; j < p.cols(); ++j) {
      if ((p.col(j) - p.col(i)).norm() > 0.0) pairs.push_back({i, j});
    }
  }
  return Graph(static_cast<int>(p.cols()), pairs);
}

// R~^K = diag(P_g) H-bar over those pairs, dense; it has the null space of R^K (Remark 2).
Eigen::MatrixXd complete_bearing_matrix(const Configuration& p) {
  const Graph pairs = distinct_pairs(p);
  return Eigen::MatrixXd(bearing_matrix_from_bearings(pairs, bearings_of(pairs, p)));
}

// Orthonormal basis of Null(A) by SVD.
Eigen::MatrixXd null_space(const Eigen::MatrixXd& A) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  return svd.matrixV().rightCols(A.cols() - numerical_rank(A));
}

// Thm 2 read off the null spaces: globally rigid iff every infinitesimal bearing motion of G(p)
// is one of G^K(p), i.e. R^K N = 0 for a basis N of Null(R). When it is not, p' = p + N x is
// bearing equivalent to p (R(p) p' = 0, Thm 1) but not congruent (R^K(p) p' != 0).
void expect_global_verdict_has_a_witness(const Graph& graph, const Configuration& p,
                                         bool globally_rigid, const std::string& what) {
  const int d = static_cast<int>(p.rows());
  const Eigen::MatrixXd R = bearing_rigidity_matrix(graph, p);
  const Eigen::MatrixXd RK = complete_bearing_matrix(p);
  const Eigen::MatrixXd N = null_space(R);
  const Eigen::MatrixXd RKN = RK * N;
  if (globally_rigid) {
    EXPECT_LT(RKN.norm(), 1e-8) << what;
    return;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(RKN, Eigen::ComputeThinV);
  ASSERT_GT(svd.singularValues()(0), 1e-8) << what;
  const Eigen::VectorXd motion = N * svd.matrixV().col(0);
  const Configuration p_other = p + 0.5 * unstack(motion, d);
  EXPECT_TRUE(bearing_equivalent(graph, p, p_other)) << what;
  EXPECT_GT((RK * stack(p_other)).norm(), 1e-6) << what;
}

TEST(RigidityGlobal, CompleteGraphRankEqualsRankOfExplicitRK) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const int d = 2 + trial % 2;
    const int n = 3 + trial % 5;
    const Configuration p = random_configuration(rng, d, n);
    EXPECT_EQ(complete_graph_rank(p), numerical_rank(bearing_rigidity_matrix(Graph::complete(n), p)));
  }
}

TEST(RigidityGlobal, CollinearCompleteGraphLosesNMinusTwoDimensions) {
  // n agents on a line: every bearing is +-u, so delta p_i = t + alpha_i u is a bearing motion
  // of G^K: the null space has dimension d + n - 1 + ... = dn - rank.
  const int d = 3, n = 5;
  Configuration p = Configuration::Zero(d, n);
  for (int i = 0; i < n; ++i) p.col(i) = (0.3 + i * i) * Eigen::Vector3d(1.0, 2.0, -0.5);
  EXPECT_EQ(complete_graph_rank(p), d * n - d - n + 1);
  EXPECT_EQ(complete_graph_rank(p), numerical_rank(bearing_rigidity_matrix(Graph::complete(n), p)));
}

TEST(RigidityGlobal, DistinctPositionPairsLeaveOutOnlyThePairsAtOnePosition) {
  // Agents 0 and 2 share a position: G^K less that one pair, in order (Thm 2's rows).
  Configuration p(2, 4);
  p << 0.0, 1.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0;
  const Graph pairs = distinct_position_pairs(p);
  EXPECT_EQ(pairs.agents(), 4);
  const std::vector<Edge> expected = {{0, 1}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  ASSERT_EQ(pairs.edge_count(), static_cast<int>(expected.size()));
  EXPECT_EQ(pairs.edges(), expected);
  EXPECT_EQ(distinct_position_pairs(Configuration::Random(3, 5)).edge_count(), 10);  // all of G^K
}

TEST(RigidityGlobal, CollinearPathIsGloballyButNotInfinitesimallyRigid) {
  // Zhao & Zelazo Fig. 2(a) and the remark after Thm 5.
  Configuration p(2, 3);
  p << 0.0, 1.0, 3.0, 0.0, 0.0, 0.0;
  const Graph path(3, {{0, 1}, {1, 2}});
  const RigidityReport report = analyze_rigidity(path, p);
  EXPECT_FALSE(report.infinitesimally_rigid);
  EXPECT_TRUE(report.globally_rigid);
}

TEST(RigidityGlobal, FlexibleSquareIsNotGloballyRigid) {
  Configuration p(2, 4);
  p << 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0;
  const Graph square(4, {{0, 1}, {1, 2}, {2, 3}, {3, 0}});
  const RigidityReport report = analyze_rigidity(square, p);
  EXPECT_FALSE(report.infinitesimally_rigid);
  EXPECT_FALSE(report.globally_rigid);
}

TEST(RigidityGlobal, CompleteGraphRankIsTheRankOfRKNotOfItsSquare) {
  // A path of three agents bent by b: R^K has a singular value of order b, R~^K^T R~^K an
  // eigenvalue of order b^2, which falls below a rank tolerance of eps |.| once b < 1e-8.
  std::mt19937_64 rng(8);
  for (int d : {2, 3}) {
    for (int k = 1; k <= 12; ++k) {
      const double bend = std::pow(10.0, -k);
      Configuration p = Configuration::Zero(d, 3);
      p(0, 1) = 1.0;
      p(1, 1) = bend;
      p(0, 2) = 2.0;
      const Eigen::MatrixXd Q = random_rotation(rng, d, M_PI);
      p = (Q * p).eval();
      const Eigen::MatrixXd RK = complete_bearing_matrix(p);
      EXPECT_EQ(complete_graph_rank(p), numerical_rank(RK)) << d << " " << bend;
      EXPECT_EQ(complete_graph_rank(p), 2 * (d - 1) + 1) << d << " " << bend;  // not collinear
      EXPECT_EQ(complete_graph_rank(p),
                numerical_rank(bearing_rigidity_matrix(Graph::complete(3), p)))
          << d << " " << bend;
    }
  }
}

TEST(RigidityGlobal, DenseAndSparseAgreeOnNearlyDegenerateFrameworks) {
  // Paths, triangles, stars and quadrilaterals at random points squashed towards a line by
  // 10^-k, k = 1..10 (above rounding): both analyses give the same rank and the same verdicts
  // (Thm 4, Thm 2). Before rank R^K was taken of R~^K itself, the dense one called the bent
  // paths globally rigid and the sparse one did not.
  std::mt19937_64 rng(9);
  const std::vector<std::vector<Edge>> graphs = {{{0, 1}, {1, 2}},                  // path
                                                 {{0, 1}, {1, 2}, {0, 2}},          // triangle
                                                 {{0, 1}, {0, 2}, {0, 3}},          // star
                                                 {{0, 1}, {1, 2}, {2, 3}, {3, 0}},  // quadrilateral
                                                 {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2}}};
  int not_global = 0, global_flexible = 0;
  for (int trial = 0; trial < 240; ++trial) {
    const int d = 2 + trial % 2;
    const std::vector<Edge>& edges = graphs[trial % graphs.size()];
    int n = 0;
    for (const Edge& e : edges) n = std::max({n, e.tail + 1, e.head + 1});
    const double squash = std::pow(10.0, -(1 + trial % 10));
    // Points on the x axis, the other coordinates shrunk to `squash`, then a random rotation.
    Configuration p = random_configuration(rng, d, n);
    p.bottomRows(d - 1) *= squash;
    p = (random_rotation(rng, d, M_PI) * p).eval();
    const Graph graph(n, edges);
    const RigidityReport dense = analyze_rigidity(graph, p);
    const RigidityReport sparse = analyze_rigidity_sparse(graph, p);
    const std::string what = "trial " + std::to_string(trial);
    EXPECT_EQ(dense.rank, sparse.rank) << what;
    EXPECT_EQ(dense.infinitesimally_rigid, sparse.infinitesimally_rigid) << what;
    EXPECT_EQ(dense.globally_rigid, sparse.globally_rigid) << what;
    EXPECT_EQ(
        dense.rank,
        numerical_rank(Eigen::MatrixXd(bearing_matrix_from_bearings(graph, bearings_of(graph, p)))))
        << what;
    if (!dense.globally_rigid) ++not_global;
    if (dense.globally_rigid && !dense.infinitesimally_rigid) ++global_flexible;
  }
  EXPECT_GT(not_global, 20);
  EXPECT_EQ(global_flexible, 0);  // no exactly collinear framework among these
}

TEST(RigidityGlobal, AgentsSharingAPositionAreAnalysedAlikeByBothPaths) {
  // The path 0-1-2-3 with p3 = p0: rank R = 3, R^K without the pair (0, 3) has rank
  // 2n - 3 = 5, so the framework is not globally rigid (Thm 2): moving agent 3 along g_23 keeps
  // every bearing of the path and changes that of the pair (1, 3).
  for (int d : {2, 3}) {
    Configuration p = Configuration::Zero(d, 4);
    p(0, 1) = 1.0;
    p(0, 2) = 1.0;
    p(1, 2) = 1.0;
    const Graph path(4, {{0, 1}, {1, 2}, {2, 3}});
    const RigidityReport sparse = analyze_rigidity_sparse(path, p);
    const RigidityReport dense = analyze_rigidity(path, p);
    EXPECT_EQ(sparse.rank, 3 * (d - 1)) << d;
    EXPECT_EQ(dense.rank, 3 * (d - 1)) << d;
    EXPECT_EQ(numerical_rank(complete_bearing_matrix(p)), required_rank(d, 4)) << d;
    EXPECT_EQ(complete_graph_rank(p), required_rank(d, 4)) << d;
    EXPECT_FALSE(sparse.globally_rigid) << d;
    EXPECT_FALSE(dense.globally_rigid) << d;
    Configuration moved = p;
    moved.col(3) += 0.5 * (p.col(3) - p.col(2)).normalized();
    EXPECT_TRUE(bearing_equivalent(path, p, moved)) << d;
    const Graph pair_13(4, {{1, 3}});
    EXPECT_FALSE(bearing_equivalent(pair_13, p, moved)) << d;
    expect_global_verdict_has_a_witness(path, p, false, "path d " + std::to_string(d));
  }
  // Random frameworks in which some agents are moved onto others they are not adjacent to.
  std::mt19937_64 rng(10);
  int shared = 0, not_global = 0, global = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int d = 2 + trial % 2, n = 4 + trial % 6;
    const auto f = testing::random_framework(rng, d, n, 0.3 + 0.1 * (trial % 5));
    Configuration p = f.positions;
    std::uniform_int_distribution<int> agent(0, n - 1);
    for (int k = 0; k <= trial % 3; ++k) p.col(agent(rng)) = p.col(agent(rng));
    if (trial % 7 == 0) p.row(d - 1).setZero();  // everything on a line (2-D) or plane
    std::vector<Edge> edges;
    for (const Edge& e : f.graph.edges()) {
      if ((p.col(e.head) - p.col(e.tail)).norm() > 0.0) edges.push_back(e);
    }
    const Graph graph(n, edges);
    if (edges.empty() || distinct_pairs(p).edge_count() == n * (n - 1) / 2) continue;
    ++shared;
    const RigidityReport sparse = analyze_rigidity_sparse(graph, p);
    const RigidityReport dense = analyze_rigidity(graph, p);
    const std::string what = "trial " + std::to_string(trial);
    EXPECT_EQ(sparse.rank, dense.rank) << what;
    EXPECT_EQ(sparse.globally_rigid, dense.globally_rigid) << what;
    // Thm 2 with R^K over the distinct pairs, and its witness.
    EXPECT_EQ(sparse.globally_rigid, numerical_rank(complete_bearing_matrix(p)) == sparse.rank)
        << what;
    expect_global_verdict_has_a_witness(graph, p, sparse.globally_rigid, what);
    (sparse.globally_rigid ? global : not_global)++;
  }
  EXPECT_GT(shared, 150);
  EXPECT_GT(not_global, 50);
  EXPECT_GT(global, 5);
}

}  // namespace
}  // namespace sextant
