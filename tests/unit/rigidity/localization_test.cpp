// Localization per rigid component: the edge-based method (Tron et al. (25), (14), (20)) and
// the node-based one (null space of R~, Kennedy et al.; (6)-(7)) agree with each other and
// with the true positions up to translation and scale, on hundreds of random frameworks.
#include "sextant/rigidity/localization.h"

#include <gtest/gtest.h>

#include <random>

#include "sextant/rigidity/components.h"
#include "sextant/geometry/geometry.h"
#include "support/frameworks.h"

namespace sextant {
namespace {

using testing::formation_file;
using testing::random_framework;

Configuration truth_of(const ComponentEmbedding& c, const Configuration& positions) {
  Configuration p(positions.rows(), static_cast<Eigen::Index>(c.agents.size()));
  for (size_t a = 0; a < c.agents.size(); ++a) p.col(a) = positions.col(c.agents[a]);
  return normalize_configuration(p);
}

TEST(Localization, EdgeAndNodeBasedAgreeOnRandomFrameworks) {
  std::mt19937_64 rng(61);
  int components = 0;
  int multi_edge = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int d = 2 + trial % 2;
    const int n = 3 + trial % 10;
    const auto f = random_framework(rng, d, n, 0.2 + 0.15 * (trial % 5));
    const ComponentAnalysis a = analyze_components(f.graph, f.bearings);
    for (const auto& component : a.rigid_components) {
      const ComponentEmbedding edge = localize_edge_based(f.graph, f.bearings, component);
      const ComponentEmbedding node = localize_node_based(f.graph, f.bearings, component);
      ASSERT_EQ(edge.agents, node.agents);
      const Configuration truth = truth_of(edge, f.positions);
      // Rigid: the bearings fix the component up to translation and scale (Zhao & Zelazo
      // Thm 6), so both normal forms equal the truth's.
      EXPECT_LT((edge.positions - truth).norm(), 1e-7) << trial;
      EXPECT_LT((node.positions - truth).norm(), 1e-7) << trial;
      EXPECT_LT(edge.residual, 1e-8);
      EXPECT_LT(node.residual, 1e-8);
      // (14): all scales positive (chirality).
      EXPECT_GT(edge.scales.minCoeff(), 0.0);
      ++components;
      multi_edge += component.size() > 1;
    }
  }
  EXPECT_GT(components, 300);
  EXPECT_GT(multi_edge, 100);
}

TEST(Localization, NoisyBearingsLocalizeCloseToTheTruth) {
  // (25) with (14) under small noise: the estimate is within a few noise levels of the truth,
  // and both methods stay close to each other.
  const Formation f = formation_file("fig7_near_cliques_shared_vertex.yaml");
  std::mt19937_64 rng(62);
  std::normal_distribution<double> normal(0.0, 1e-4);
  Bearings noisy = f.bearings;
  for (int k = 0; k < noisy.cols(); ++k) {
    Eigen::VectorXd w(2);
    w << normal(rng), normal(rng);
    noisy.col(k) = (noisy.col(k) + project(noisy.col(k), w)).normalized();
  }
  const ComponentAnalysis a = analyze_components(f.graph, f.bearings);
  ASSERT_EQ(a.rigid_components.size(), 2u);
  for (const auto& component : a.rigid_components) {
    const ComponentEmbedding edge = localize_edge_based(f.graph, noisy, component);
    const ComponentEmbedding node = localize_node_based(f.graph, noisy, component);
    const Configuration truth = truth_of(edge, f.positions);
    // Within ten noise levels (sigma = 1e-4; the estimates are 2.0e-4 and 2.4e-4 off).
    EXPECT_LT((edge.positions - truth).norm(), 10 * 1e-4);
    EXPECT_LT((node.positions - truth).norm(), 10 * 1e-4);
    EXPECT_GE(edge.scales.minCoeff(), 0.0);
  }
}

}  // namespace
}  // namespace sextant
