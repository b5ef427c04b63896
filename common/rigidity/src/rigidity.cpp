#include "sextant/rigidity/rigidity.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "sextant/base/error.h"
#include "sextant/geometry/geometry.h"
#include "sparse_target.h"

namespace sextant {

Eigen::VectorXd stack(const Eigen::Ref<const Configuration>& positions) {
  return Eigen::Map<const Eigen::VectorXd>(Configuration(positions).data(), positions.size());
}

Configuration unstack(const Eigen::Ref<const Eigen::VectorXd>& p, int d) {
  SEXTANT_DEMAND(d > 0 && p.size() % d == 0);
  return Eigen::Map<const Configuration>(Eigen::VectorXd(p).data(), d, p.size() / d);
}

Bearings bearings_of(const Graph& graph, const Eigen::Ref<const Configuration>& positions) {
  SEXTANT_DEMAND(positions.cols() == graph.agents());
  Bearings g(positions.rows(), graph.edge_count());
  for (int k = 0; k < graph.edge_count(); ++k) {
    const Edge& e = graph.edge(k);
    const Eigen::VectorXd e_k = positions.col(e.head) - positions.col(e.tail);  // (3)
    const double length = e_k.norm();
    SEXTANT_DEMAND(length > 0.0);
    g.col(k) = e_k / length;
  }
  return g;
}

namespace {

// Triplets of diag(W_k) H-bar where W_k is the d x d block of edge k.
template <typename BlockFn>
Eigen::SparseMatrix<double> block_times_incidence(const Graph& graph, int d, BlockFn block) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<size_t>(2 * d * d) * graph.edge_count());
  for (int k = 0; k < graph.edge_count(); ++k) {
    const Eigen::MatrixXd W = block(k);
    const Edge& e = graph.edge(k);
    for (int r = 0; r < d; ++r) {
      for (int c = 0; c < d; ++c) {
        if (W(r, c) == 0.0) continue;
        triplets.emplace_back(d * k + r, d * e.head + c, W(r, c));
        triplets.emplace_back(d * k + r, d * e.tail + c, -W(r, c));
      }
    }
  }
  Eigen::SparseMatrix<double> A(d * graph.edge_count(), d * graph.agents());
  A.setFromTriplets(triplets.begin(), triplets.end());
  return A;
}

}  // namespace

Eigen::SparseMatrix<double> bearing_rigidity_matrix_sparse(
    const Graph& graph, const Eigen::Ref<const Configuration>& positions) {
  SEXTANT_DEMAND(positions.cols() == graph.agents());
  const int d = static_cast<int>(positions.rows());
  return block_times_incidence(graph, d, [&](int k) -> Eigen::MatrixXd {
    const Edge& e = graph.edge(k);
    const Eigen::VectorXd e_k = positions.col(e.head) - positions.col(e.tail);
    return projection(e_k) / e_k.norm();  // Lemma 2, (5)
  });
}

Eigen::MatrixXd bearing_rigidity_matrix(const Graph& graph,
                                        const Eigen::Ref<const Configuration>& positions) {
  return Eigen::MatrixXd(bearing_rigidity_matrix_sparse(graph, positions));
}

Eigen::SparseMatrix<double> bearing_matrix_from_bearings(const Graph& graph,
                                                         const Eigen::Ref<const Bearings>& g) {
  SEXTANT_DEMAND(g.cols() == graph.edge_count());
  const int d = static_cast<int>(g.rows());
  // Remark 2: R~ = diag(P_g*k) H-bar.
  return block_times_incidence(graph, d,
                               [&](int k) -> Eigen::MatrixXd { return projection(g.col(k)); });
}

Eigen::MatrixXd bearing_laplacian(const Graph& graph, const Eigen::Ref<const Bearings>& g) {
  const Eigen::SparseMatrix<double> Rt = bearing_matrix_from_bearings(graph, g);
  // P_g is idempotent, so R~^T R~ = H-bar^T diag(P_gk) H-bar.
  return Eigen::MatrixXd(Rt.transpose() * Rt);
}

Eigen::MatrixXd distance_rigidity_matrix(const Graph& graph,
                                         const Eigen::Ref<const Configuration>& positions) {
  const int d = static_cast<int>(positions.rows());
  Eigen::MatrixXd RD = Eigen::MatrixXd::Zero(graph.edge_count(), d * graph.agents());
  for (int k = 0; k < graph.edge_count(); ++k) {
    const Edge& e = graph.edge(k);
    const Eigen::VectorXd e_k = positions.col(e.head) - positions.col(e.tail);
    RD.block(k, d * e.head, 1, d) = e_k.transpose();
    RD.block(k, d * e.tail, 1, d) = -e_k.transpose();
  }
  return RD;
}

namespace {

double default_rank_tolerance(Eigen::Index rows, Eigen::Index cols, double sigma_max) {
  return static_cast<double>(std::max(rows, cols)) * std::numeric_limits<double>::epsilon() *
         sigma_max;
}

// Singular values of A (descending) and its numerical rank, as numerical_rank counts it.
struct SingularValues {
  Eigen::VectorXd sigma;
  int rank = 0;
};

SingularValues singular_values(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  SingularValues out;
  if (A.size() == 0) return out;
  out.sigma = Eigen::BDCSVD<Eigen::MatrixXd>(A).singularValues();
  if (out.sigma.size() == 0) return out;
  const double tolerance = default_rank_tolerance(A.rows(), A.cols(), out.sigma(0));
  out.rank = static_cast<int>((out.sigma.array() > tolerance).count());
  return out;
}

// Thm 11: the eigenvalues of R~^T R~ are the squares of the singular values of R~; under
// rigidity d + 1 of them vanish and lambda_{d+2} = sigma_{dn-d-1}^2.
double lambda_d_plus_2(const SingularValues& s, int d, int n) {
  const int required = required_rank(d, n);
  if (required <= 0 || s.rank != required) return 0.0;
  return s.sigma(required - 1) * s.sigma(required - 1);
}

}  // namespace

int numerical_rank(const Eigen::Ref<const Eigen::MatrixXd>& A, double tolerance) {
  if (A.size() == 0) return 0;
  if (tolerance < 0.0) return singular_values(A).rank;
  Eigen::BDCSVD<Eigen::MatrixXd> svd(A);
  return static_cast<int>((svd.singularValues().array() > tolerance).count());
}

int required_rank(int d, int n) { return d * n - d - 1; }

double rigidity_eigenvalue(const Graph& graph, const Eigen::Ref<const Bearings>& g) {
  const int d = static_cast<int>(g.rows());
  return lambda_d_plus_2(singular_values(Eigen::MatrixXd(bearing_matrix_from_bearings(graph, g))),
                         d, graph.agents());
}

Graph distinct_position_pairs(const Eigen::Ref<const Configuration>& positions) {
  const int n = static_cast<int>(positions.cols());
  std::vector<Edge> pairs;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if ((positions.col(j) - positions.col(i)).norm() > 0.0) pairs.push_back({i, j});
    }
  }
  return Graph(n, std::move(pairs));
}

int complete_graph_rank(const Eigen::Ref<const Configuration>& positions) {
  // The rows of R~^K: the pairs at distinct positions (a pair at one position has no bearing).
  const Graph distinct_pairs = distinct_position_pairs(positions);
  return numerical_rank(Eigen::MatrixXd(
      bearing_matrix_from_bearings(distinct_pairs, bearings_of(distinct_pairs, positions))));
}

RigidityReport analyze_rigidity(const Graph& graph,
                                const Eigen::Ref<const Configuration>& positions) {
  RigidityReport report;
  report.dimension = static_cast<int>(positions.rows());
  report.agents = graph.agents();
  report.edges = graph.edge_count();
  report.required_rank = required_rank(report.dimension, report.agents);
  // R~ = diag(P_gk) H-bar = diag(|e_k|) R(p) has the rank and null space of R(p) (Lemma 2,
  // Remark 2) with rows of one scale, so one tolerance fits every edge length.
  const SingularValues s = singular_values(
      Eigen::MatrixXd(bearing_matrix_from_bearings(graph, bearings_of(graph, positions))));
  report.rank = s.rank;
  report.rank_decided_by = "svd";
  report.infinitesimally_rigid = report.rank == report.required_rank;  // Thm 4
  // Thm 5: infinitesimal rigidity implies global rigidity; otherwise test Thm 2,
  // rank R^K = rank R.
  report.globally_rigid =
      report.infinitesimally_rigid || complete_graph_rank(positions) == report.rank;
  report.rigidity_eigenvalue = lambda_d_plus_2(s, report.dimension, report.agents);  // Thm 11
  return report;
}

bool bearing_equivalent(const Graph& graph, const Eigen::Ref<const Configuration>& p,
                        const Eigen::Ref<const Configuration>& p_other, double tolerance) {
  const Eigen::VectorXd residual =
      bearing_rigidity_matrix_sparse(graph, p) * stack(p_other);  // Thm 1
  return residual.lpNorm<Eigen::Infinity>() <= tolerance * std::max(1.0, p_other.norm());
}

bool bearing_congruent(const Eigen::Ref<const Configuration>& p,
                       const Eigen::Ref<const Configuration>& p_other, double tolerance) {
  return bearing_equivalent(Graph::complete(static_cast<int>(p.cols())), p, p_other, tolerance);
}

Eigen::VectorXd centroid(const Eigen::Ref<const Configuration>& positions) {
  return positions.rowwise().mean();
}

double scale(const Eigen::Ref<const Configuration>& positions) {
  const Eigen::VectorXd c = centroid(positions);
  return std::sqrt((positions.colwise() - c).squaredNorm() / positions.cols());
}

void place_target(const Graph& graph, const Eigen::Ref<const Bearings>& g_star,
                  const Configuration& Q, const Eigen::Ref<const Eigen::VectorXd>& centroid_target,
                  double scale_target, TargetFormation& result) {
  const int n = graph.agents();
  // Sign of alpha (Remark 2): sum_k g*_k . (q_j - q_i) must be positive.
  double agreement = 0.0;
  for (int k = 0; k < graph.edge_count(); ++k) {
    const Edge& e = graph.edge(k);
    agreement += g_star.col(k).dot(Q.col(e.head) - Q.col(e.tail));
  }
  const double alpha =
      (agreement < 0.0 ? -1.0 : 1.0) * scale_target * std::sqrt(static_cast<double>(n)) / Q.norm();
  result.positions = (alpha * Q).colwise() + centroid_target;
  double residual = 0.0;
  for (int k = 0; k < graph.edge_count(); ++k) {
    const Edge& e = graph.edge(k);
    const Eigen::VectorXd e_k = result.positions.col(e.head) - result.positions.col(e.tail);
    const double length = e_k.norm();
    residual = std::max(residual, length > 0.0 ? (e_k / length - g_star.col(k)).norm() : 2.0);
  }
  result.residual = residual;
}

TargetFormation target_formation(const Graph& graph, const Eigen::Ref<const Bearings>& g_star,
                                 const Eigen::Ref<const Eigen::VectorXd>& centroid_target,
                                 double scale_target) {
  const int d = static_cast<int>(g_star.rows());
  const int n = graph.agents();
  SEXTANT_DEMAND(centroid_target.size() == d && n >= 2);
  // The dense eigen-solve is cubic in dn: large frameworks take one sparse solve instead.
  if (d * n > kDenseTargetLimit && graph.edge_count() > 0) {
    return target_formation_sparse(graph, g_star, centroid_target, scale_target);
  }
  Eigen::MatrixXd L = bearing_laplacian(graph, g_star);
  // Remark 2: the null space of R~ is span{1 (x) I_d, p*}. Deflate the translations with an
  // exact projector so that q is the eigenvector of the smallest eigenvalue left.
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(d * n, d);
  for (int i = 0; i < n; ++i) T.block(d * i, 0, d, d).setIdentity();
  T /= std::sqrt(static_cast<double>(n));
  const Eigen::MatrixXd Pt = Eigen::MatrixXd::Identity(d * n, d * n) - T * T.transpose();
  // Gershgorin: every eigenvalue of L is below its largest absolute row sum.
  const double shift = 2.0 * L.cwiseAbs().rowwise().sum().maxCoeff() + 1.0;
  L = Pt * L * Pt + shift * T * T.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(L);
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  const double tol = kEigenvalueTolerance * std::max(1.0, lambda(lambda.size() - 1));
  TargetFormation result;
  result.null_dimension = d + static_cast<int>((lambda.array() <= tol).count());
  Eigen::VectorXd q = Pt * eig.eigenvectors().col(0);
  place_target(graph, g_star, unstack(q, d), centroid_target, scale_target, result);
  return result;
}

}  // namespace sextant
