// The exact certificate of exact_rank.h (rank over F_p by Wiedemann and Berlekamp-Massey)
// against the dense rank test of Zhao & Zelazo Thm 4: the residue map is a ring homomorphism on
// doubles; certified implies rank dn - d - 1 on random frameworks; exactly flexible frameworks
// (collinear, K_{3,3} on a conic, trees, rings) are never certified, however close to rigid
// floating point makes them look, and rigid ones a hair away from them are.
#include "sextant/rigidity/exact_rank.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sextant/generate/frameworks.h"
#include "sextant/rigidity/framework_analysis.h"
#include "sparse_rank.h"
#include "support/frameworks.h"

namespace sextant {
namespace {

constexpr std::uint64_t P = kExactRankPrime;

std::uint64_t mulmod(std::uint64_t a, std::uint64_t b) { return a * b % P; }

TEST(ExactRank, ResidueIsARingHomomorphismOnDoubles) {
  EXPECT_EQ(residue_of(0.0), 0u);
  EXPECT_EQ(residue_of(1.0), 1u);
  EXPECT_EQ(residue_of(3.0), 3u);
  EXPECT_EQ(residue_of(-3.0), P - 3);
  EXPECT_EQ(mulmod(residue_of(0.5), 2), 1u);  // 1/2
  EXPECT_EQ(mulmod(residue_of(std::ldexp(1.0, -1000)), residue_of(std::ldexp(1.0, 1000))), 1u);
  EXPECT_EQ(residue_of(std::ldexp(1.0, 31)), 1u);  // 2^31 = 1 mod 2^31 - 1
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    // Sums of doubles of one binade and products of 26-bit mantissas are exact in double.
    const double a = std::ldexp(std::floor(std::ldexp(u(rng), 26)), -20 + trial % 40);
    const double b = std::ldexp(std::floor(std::ldexp(u(rng), 26)), -20 + trial % 37);
    ASSERT_EQ(residue_of(a * b), mulmod(residue_of(a), residue_of(b))) << a << " " << b;
    const double x = u(rng), y = u(rng);
    const double s = x + y;
    if (s - x == y && s - y == x) {  // exact sum (Sterbenz-like check)
      ASSERT_EQ(residue_of(s), (residue_of(x) + residue_of(y)) % P) << x << " " << y;
    }
    ASSERT_EQ((residue_of(x) + residue_of(-x)) % P, 0u);
  }
}

TEST(ExactRank, CertifiedRandomFrameworksHaveTheRequiredRankAndRigidOnesAreCertified) {
  std::mt19937_64 rng(905);
  int rigid = 0, certified = 0, flexible = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int d = 2 + trial % 2;
    const auto f = testing::random_framework(rng, d, 4 + trial % 14, 0.15 + 0.1 * (trial % 7));
    const bool is_rigid = analyze_rigidity(f.graph, f.positions).infinitesimally_rigid;
    const ExactRankCertificate c = certify_rank_modular(f.graph, f.positions);
    rigid += is_rigid;
    flexible += !is_rigid;
    if (c.rigid) {
      ++certified;
      EXPECT_TRUE(is_rigid) << trial;  // sound
    } else if (is_rigid) {
      ADD_FAILURE() << "rigid but not certified, trial " << trial << ": " << c.why;
    }
  }
  EXPECT_GT(flexible, 50);
  EXPECT_GT(rigid, 50);
  EXPECT_EQ(certified, rigid);  // random positions are well conditioned: the QR agrees
}

TEST(ExactRank, DecidesExactlyWhereFloatingPointCannot) {
  // A triangle and agent 3 joined to 0 and 1 (Certificate.CollinearVertexAdditionIsRefused):
  // on the line through 0 and 1 it slides (flexible); 1e-9 off the line it is rigid, which the
  // margin of the combinatorial certificate cannot accept but exact arithmetic proves.
  Configuration p(2, 4);
  p << 0.0, 1.0, 0.3, 2.5,  //
      0.0, 0.0, 0.8, 0.0;
  const Graph g(4, {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}});
  const ExactRankCertificate on = certify_rank_modular(g, p);
  EXPECT_TRUE(on.attempted);
  EXPECT_FALSE(on.rigid);
  for (double off : {1e-9, 1e-15, std::ldexp(1.0, -60)}) {
    Configuration q = p;
    q(1, 3) = off;
    EXPECT_TRUE(certify_rank_modular(g, q).rigid) << off;
  }
  // K_{3,3} is generically minimally rigid in the plane (9 = 2n - 3 edges) and infinitesimally
  // flexible with its six agents on a conic (here xy = 1, exact in binary); bearing and distance
  // rigidity agree in 2-D, so R(p) loses rank there, and exactly.
  Configuration conic(2, 6);
  conic << 1.0, 2.0, 4.0, 0.5, 0.25, 8.0,  //
      1.0, 0.5, 0.25, 2.0, 4.0, 0.125;
  std::vector<Edge> k33;
  for (int a = 0; a < 3; ++a) {
    for (int b = 3; b < 6; ++b) k33.push_back({a, b});
  }
  const Graph bipartite(6, k33);
  const ExactRankCertificate flexible = certify_rank_modular(bipartite, conic);
  EXPECT_TRUE(flexible.attempted);
  EXPECT_TRUE(flexible.square);
  EXPECT_FALSE(flexible.rigid);
  EXPECT_FALSE(analyze_rigidity(bipartite, conic).infinitesimally_rigid);
  Configuration moved = conic;
  moved(1, 5) += std::ldexp(1.0, -40);  // off the conic by 2^-40
  EXPECT_TRUE(certify_rank_modular(bipartite, moved).rigid);
  // Every agent on one line in 3-D, complete graph: never rigid. The line must be exact in
  // binary: c u with u a random unit vector is off the line by rounding, and exactly that
  // framework is rigid (certified below).
  Configuration line(3, 8), rounded(3, 8);
  const Eigen::Vector3d direction(1.0, 0.5, -0.25);
  std::mt19937_64 rng(906);
  const Eigen::Vector3d unit = testing::random_unit(rng, 3);
  for (int i = 0; i < 8; ++i) {
    line.col(i) = (0.375 * i + 0.125 * (i % 3)) * direction;
    rounded.col(i) = (0.3 * i + 0.1 * (i % 3)) * unit;
  }
  const ExactRankCertificate collinear = certify_rank_modular(Graph::complete(8), line);
  EXPECT_TRUE(collinear.attempted);
  EXPECT_FALSE(collinear.rigid);
  EXPECT_FALSE(analyze_rigidity(Graph::complete(8), rounded).infinitesimally_rigid);
  EXPECT_TRUE(certify_rank_modular(Graph::complete(8), rounded).rigid);
}

TEST(ExactRank, TreesRingsAndCountsAreNeverCertified) {
  std::mt19937_64 rng(907);
  for (int trial = 0; trial < 40; ++trial) {
    const int d = 2 + trial % 2, n = 5 + trial % 9;
    const Configuration p = testing::random_configuration(rng, d, n);
    std::vector<Edge> tree, ring;
    for (int i = 1; i < n; ++i) tree.push_back({std::uniform_int_distribution<int>(0, i - 1)(rng), i});
    for (int i = 0; i < n; ++i) ring.push_back({i, (i + 1) % n});
    EXPECT_FALSE(certify_rank_modular(Graph(n, tree), p).rigid) << trial;
    EXPECT_FALSE(certify_rank_modular(Graph(n, ring), p).rigid) << trial;
    // Two complete graphs joined by one edge: rows enough, one relative motion left.
    std::vector<Edge> two;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        two.push_back({i, j});
        two.push_back({n + i, n + j});
      }
    }
    two.push_back({0, n});
    Configuration pp(d, 2 * n);
    pp << p, testing::random_configuration(rng, d, n);
    const ExactRankCertificate joined = certify_rank_modular(Graph(2 * n, two), pp);
    EXPECT_TRUE(joined.attempted) << joined.why;
    EXPECT_FALSE(joined.rigid) << trial;
  }
  // Too few rows: refused before any work, with the count.
  const ExactRankCertificate few = certify_rank_modular(Graph(4, {{0, 1}, {1, 2}}),
                                                        testing::random_configuration(rng, 2, 4));
  EXPECT_FALSE(few.attempted);
  EXPECT_NE(few.why.find("dn - d - 1 = 5"), std::string::npos) << few.why;
}

TEST(ExactRank, HennebergFrameworksWithEdgeSplitsAreCertified) {
  // The frameworks the combinatorial certificate leaves as triangles (docs/performance.md):
  // edge splits at random positions. Rigid generically; the exact test proves it for these
  // positions, and the dense rank agrees where it can be computed.
  std::mt19937_64 rng(908);
  for (int n : {20, 60, 150}) {
    const Formation f = testing::random_henneberg_framework(rng, n, 0.5);
    const ExactRankCertificate c = certify_rank_modular(f.graph, f.positions);
    EXPECT_TRUE(c.square);
    EXPECT_TRUE(c.rigid) << n << ": " << c.why;
    EXPECT_EQ(c.order, 2 * n - 3);
    EXPECT_TRUE(analyze_rigidity(f.graph, f.positions).infinitesimally_rigid) << n;
  }
  for (int n : {20, 80}) {  // 3-D: the non-square B = A^T D1 A D2
    const Formation f = henneberg_framework(rng, 3, n, 0.5);
    const ExactRankCertificate c = certify_rank_modular(f.graph, f.positions);
    EXPECT_FALSE(c.square);
    EXPECT_TRUE(c.rigid) << n << ": " << c.why;
  }
  // One edge fewer: flexible, and never certified.
  Formation f = testing::random_henneberg_framework(rng, 150, 0.5);
  std::vector<Edge> edges = f.graph.edges();
  edges.erase(edges.begin() + 40);
  EXPECT_FALSE(certify_rank_modular(Graph(150, edges), f.positions).rigid);
}

TEST(ExactRank, TheDrawDecidesSuccessNotTheAnswer) {
  std::mt19937_64 rng(909);
  const Formation f = testing::random_henneberg_framework(rng, 100, 0.5);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    ExactRankOptions o;
    o.seed = seed;
    EXPECT_TRUE(certify_rank_modular(f.graph, f.positions, o).rigid) << seed;
  }
  ExactRankOptions cheap;
  cheap.operation_limit = 1e3;
  const ExactRankCertificate skipped = certify_rank_modular(f.graph, f.positions, cheap);
  EXPECT_FALSE(skipped.attempted);
  EXPECT_FALSE(skipped.rigid);
  EXPECT_NE(skipped.why.find("limit"), std::string::npos) << skipped.why;
}

TEST(ExactRank, DecidesTheSparseAnalysisWhereTheFactorisationWouldFillIn) {
  // analyze_rigidity_sparse tries the exact rank when CHOLMOD predicts more than
  // exact_flop_threshold flops; a threshold of 0 sends every uncertified framework there.
  std::mt19937_64 rng(910);
  const Formation f = testing::random_henneberg_framework(rng, 400, 0.5);
  SparseRigidityOptions eager;
  eager.exact_flop_threshold = 0.0;
  const RigidityReport exact = analyze_rigidity_sparse(f.graph, f.positions, eager);
  EXPECT_EQ(exact.rank_decided_by, "modular");
  EXPECT_TRUE(exact.infinitesimally_rigid);
  EXPECT_TRUE(exact.globally_rigid);
  EXPECT_EQ(exact.rank, required_rank(2, 400));
  // lambda_{d+2} is not factored for either (the threshold applies to it too): a Lanczos upper
  // bound, at least the dense value (Courant-Fischer).
  EXPECT_TRUE(std::isnan(exact.rigidity_eigenvalue));
  EXPECT_GE(exact.rigidity_eigenvalue_upper_bound,
            analyze_rigidity(f.graph, f.positions).rigidity_eigenvalue * (1 - 1e-9));
  // The default threshold leaves this small framework to the algebra, with the same verdict.
  const RigidityReport algebra = analyze_rigidity_sparse(f.graph, f.positions);
  EXPECT_NE(algebra.rank_decided_by, "modular");
  EXPECT_EQ(algebra.rank, exact.rank);
  // Not rigid (an edge removed): the exact test proves nothing and the QR decides as before.
  std::vector<Edge> edges = f.graph.edges();
  edges.pop_back();
  const RigidityReport flexible = analyze_rigidity_sparse(Graph(400, edges), f.positions, eager);
  EXPECT_EQ(flexible.rank_decided_by, "qr");
  EXPECT_FALSE(flexible.infinitesimally_rigid);
  EXPECT_EQ(flexible.rank, required_rank(2, 400) - 1);
  // The whole analysis reports one component of every edge when the rank is exact.
  AnalysisOptions options;
  options.exact_flop_threshold = 0.0;
  const FrameworkAnalysis a = analyze_framework(f.graph, f.positions, f.bearings, options);
  EXPECT_TRUE(a.sparse);
  EXPECT_EQ(a.rigidity.rank_decided_by, "modular");
  ASSERT_EQ(a.components.rigid_components.size(), 1u);
  EXPECT_EQ(a.components.rigid_components[0].size(), f.graph.edges().size());
  EXPECT_EQ(analysis_json(a)["rank_decided_by"], "modular");
}

}  // namespace
}  // namespace sextant
