// Sparse rank-revealing QR (SuiteSparseQR) against the dense SVD: ranks, null spaces, the rank
// tests of Zhao & Zelazo Thm 2 and 4, and lambda_{d+2} of Thm 11.
#include "sparse_rank.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <random>

#include "support/frameworks.h"

namespace sextant {
namespace {

using testing::random_framework;

TEST(SparseRank, RankAndNullSpaceMatchTheDenseSvd) {
  std::mt19937_64 rng(71);
  for (int trial = 0; trial < 250; ++trial) {
    const int d = 2 + trial % 2;
    const auto f = random_framework(rng, d, 3 + trial % 12, 0.2 + 0.1 * (trial % 5));
    if (f.graph.edge_count() == 0) continue;
    const Eigen::SparseMatrix<double> R = bearing_rigidity_matrix_sparse(f.graph, f.positions);
    const int rank = numerical_rank(Eigen::MatrixXd(R));
    EXPECT_EQ(sparse_rank(R), rank) << trial;
    const Eigen::MatrixXd N = sparse_null_space(R);
    EXPECT_EQ(N.cols(), R.cols() - rank);
    EXPECT_LT((R * N).norm(), 1e-9 * std::max(1.0, Eigen::MatrixXd(R).norm()));
    EXPECT_LT((N.transpose() * N - Eigen::MatrixXd::Identity(N.cols(), N.cols())).norm(), 1e-10);
  }
}

TEST(SparseRank, RigidityReportMatchesTheDenseOne) {
  std::mt19937_64 rng(72);
  for (int trial = 0; trial < 60; ++trial) {
    const int d = 2 + trial % 2;
    const auto f = random_framework(rng, d, 4 + trial % 8, 0.3 + 0.1 * (trial % 5));
    const RigidityReport dense = analyze_rigidity(f.graph, f.positions);
    const RigidityReport sparse = analyze_rigidity_sparse(f.graph, f.positions);
    EXPECT_EQ(sparse.rank, dense.rank);
    EXPECT_EQ(sparse.infinitesimally_rigid, dense.infinitesimally_rigid);
    EXPECT_EQ(sparse.globally_rigid, dense.globally_rigid);
    if (dense.infinitesimally_rigid) {
      const double lambda = rigidity_eigenvalue_sparse(f.graph, f.bearings);
      EXPECT_NEAR(lambda, dense.rigidity_eigenvalue, 1e-6 * dense.rigidity_eigenvalue) << trial;
    }
  }
}

TEST(SparseRank, CollinearFrameworkIsGloballyButNotInfinitesimallyRigid) {
  // Zhao & Zelazo Fig. 2(a) / after Thm 5: a path on one line.
  const Graph g(3, {{0, 1}, {1, 2}});
  Configuration p(2, 3);
  p << 0, 1, 3, 0, 0, 0;
  const RigidityReport r = analyze_rigidity_sparse(g, p);
  EXPECT_FALSE(r.infinitesimally_rigid);
  EXPECT_TRUE(r.globally_rigid);
}

TEST(SparseRank, RigidityEigenvalueOfMinimallyRigidFrameworksIsPositive) {
  // Henneberg frameworks (Laman graphs at random points) are rigid (Thm 8, Thm 4), and many
  // are badly conditioned: lambda_{d+2} of Thm 11 ranges down to 1e-16. Rigid means a positive
  // lambda_{d+2}, here sigma_{dn-d-1}(R~)^2 from the dense SVD, which the inverse iteration
  // matches (before: 0 whenever lambda_{d+2} < 1e-9 max diag).
  std::mt19937_64 rng(74);
  int below_old_cut = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const int n = 50 + 25 * (trial % 6);
    const Formation f = testing::random_henneberg_framework(rng, n);
    const RigidityReport sparse = analyze_rigidity_sparse(f.graph, f.positions);
    ASSERT_TRUE(sparse.infinitesimally_rigid) << trial;
    ASSERT_EQ(sparse.rank, 2 * n - 3) << trial;
    const Eigen::MatrixXd Rt(bearing_matrix_from_bearings(f.graph, f.bearings));
    const Eigen::VectorXd sigma = Eigen::BDCSVD<Eigen::MatrixXd>(Rt).singularValues();
    const double expected = std::pow(sigma(2 * n - 4), 2);
    EXPECT_TRUE(sparse.rigidity_eigenvalue_unresolved.empty())
        << trial << ": " << sparse.rigidity_eigenvalue_unresolved;
    EXPECT_NEAR(sparse.rigidity_eigenvalue, expected, 1e-6 * expected) << trial;
    EXPECT_NEAR(rigidity_eigenvalue_sparse(f.graph, f.bearings), expected, 1e-6 * expected);
    const RigidityReport dense = analyze_rigidity(f.graph, f.positions);
    EXPECT_NEAR(dense.rigidity_eigenvalue, expected, 1e-8 * expected) << trial;
    if (expected < 1e-9) ++below_old_cut;
  }
  EXPECT_GE(below_old_cut, 3);
}

TEST(SparseRank, RigidFrameworkOfAThousandAgentsNeverReportsAZeroEigenvalue) {
  // The framework of issue 8: 1000 agents, minimally rigid, lambda_{d+2} about 2.5e-16.
  std::mt19937_64 rng(1);
  const Formation f = testing::random_henneberg_framework(rng, 1000);
  const RigidityReport r = analyze_rigidity_sparse(f.graph, f.positions);
  ASSERT_TRUE(r.infinitesimally_rigid);
  // The seed fixes the framework, so the outcome is fixed too: resolved, positive, and the
  // dense SVD's value (a Ritz value bounds lambda_{d+2} from above; the dense SVD of this R~
  // gives 2.5466e-16). NaN (unresolved) fails here.
  ASSERT_FALSE(std::isnan(r.rigidity_eigenvalue)) << r.rigidity_eigenvalue_unresolved;
  EXPECT_TRUE(r.rigidity_eigenvalue_unresolved.empty());
  EXPECT_GT(r.rigidity_eigenvalue, 0.0);
  EXPECT_NEAR(r.rigidity_eigenvalue, 2.5466e-16, 1e-4 * 2.5466e-16);
}

}  // namespace
}  // namespace sextant
