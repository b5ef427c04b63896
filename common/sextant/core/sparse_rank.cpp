#include "sextant/core/sparse_rank.h"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SPQRSupport>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "sextant/core/error.h"

namespace sextant {

namespace {

using SpqrMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;

void factor(Eigen::SPQR<SpqrMatrix>& qr, const Eigen::SparseMatrix<double>& A, double tolerance) {
  if (tolerance >= 0.0) qr.setPivotThreshold(tolerance);
  qr.compute(SpqrMatrix(A));
  if (qr.info() != Eigen::Success) throw std::runtime_error("SuiteSparseQR failed");
}

}  // namespace

double default_sparse_tolerance(const Eigen::SparseMatrix<double>& A) {
  double max_norm = 0.0;
  for (int j = 0; j < A.outerSize(); ++j) max_norm = std::max(max_norm, A.col(j).norm());
  if (max_norm == 0.0) max_norm = 1.0;
  return 20.0 * static_cast<double>(A.rows() + A.cols()) * max_norm *
         std::numeric_limits<double>::epsilon();
}

int sparse_rank(const Eigen::SparseMatrix<double>& A, double tolerance) {
  if (A.rows() == 0 || A.cols() == 0 || A.nonZeros() == 0) return 0;
  Eigen::SPQR<SpqrMatrix> qr;
  factor(qr, A, tolerance);
  return static_cast<int>(qr.rank());
}

Eigen::MatrixXd sparse_null_space(const Eigen::SparseMatrix<double>& A, double tolerance) {
  const Eigen::Index n = A.cols();
  if (A.rows() == 0 || A.nonZeros() == 0) return Eigen::MatrixXd::Identity(n, n);
  Eigen::SPQR<SpqrMatrix> qr;
  factor(qr, A, tolerance);
  const Eigen::Index rank = qr.rank();
  const SpqrMatrix R = qr.matrixR();
  const auto E = qr.colsPermutation().indices();
  // Walk the columns of R: a column whose lowest nonzero reaches the next row is a pivot (live)
  // column, every other column is free. This reads staircase and squeezed forms alike.
  std::vector<Eigen::Index> pivots;
  std::vector<Eigen::Index> free_columns;
  Eigen::Index row = 0;
  for (Eigen::Index c = 0; c < R.cols(); ++c) {
    Eigen::Index lowest = -1;
    for (SpqrMatrix::InnerIterator it(R, c); it; ++it) {
      if (it.row() < rank && it.value() != 0.0) lowest = std::max<Eigen::Index>(lowest, it.row());
    }
    if (row < rank && lowest == row) {
      pivots.push_back(c);
      ++row;
    } else {
      free_columns.push_back(c);
    }
  }
  SEXTANT_DEMAND(static_cast<Eigen::Index>(pivots.size()) == rank);
  const Eigen::Index k = static_cast<Eigen::Index>(free_columns.size());
  if (k == 0) return Eigen::MatrixXd(n, 0);
  // R_p (rank x rank, upper triangular) and the free columns R_f (rank x k).
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::MatrixXd Rf = Eigen::MatrixXd::Zero(rank, k);
  std::vector<Eigen::Index> pivot_slot(R.cols(), -1);
  for (Eigen::Index s = 0; s < rank; ++s) pivot_slot[pivots[s]] = s;
  for (Eigen::Index c = 0; c < R.cols(); ++c) {
    for (SpqrMatrix::InnerIterator it(R, c); it; ++it) {
      if (it.row() >= rank) continue;
      if (pivot_slot[c] >= 0) triplets.emplace_back(it.row(), pivot_slot[c], it.value());
    }
  }
  for (Eigen::Index f = 0; f < k; ++f) {
    for (SpqrMatrix::InnerIterator it(R, free_columns[f]); it; ++it) {
      if (it.row() < rank) Rf(it.row(), f) = it.value();
    }
  }
  Eigen::SparseMatrix<double> Rp(rank, rank);
  Rp.setFromTriplets(triplets.begin(), triplets.end());
  const Eigen::MatrixXd X = Rp.triangularView<Eigen::Upper>().solve(-Rf);
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(n, k);
  for (Eigen::Index f = 0; f < k; ++f) {
    for (Eigen::Index s = 0; s < rank; ++s) N(E(pivots[s]), f) = X(s, f);
    N(E(free_columns[f]), f) = 1.0;
  }
  Eigen::HouseholderQR<Eigen::MatrixXd> orth(N);
  return orth.householderQ() * Eigen::MatrixXd::Identity(n, k);
}

RigidityReport analyze_rigidity_sparse(const Graph& graph,
                                       const Eigen::Ref<const Configuration>& positions) {
  RigidityReport report;
  const int d = static_cast<int>(positions.rows());
  const int n = graph.agents();
  report.dimension = d;
  report.agents = n;
  report.edges = graph.edge_count();
  report.required_rank = required_rank(d, n);
  report.rank = sparse_rank(bearing_rigidity_matrix_sparse(graph, positions));
  report.infinitesimally_rigid = report.rank == report.required_rank;  // Thm 4
  // rank R^K (Thm 2). Distinct and not collinear: the complete graph is infinitesimally rigid.
  bool distinct = true;
  {
    std::vector<int> order(n);
    for (int i = 0; i < n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      for (int r = 0; r < d; ++r) {
        if (positions(r, a) != positions(r, b)) return positions(r, a) < positions(r, b);
      }
      return false;
    });
    for (int i = 1; i < n && distinct; ++i) {
      distinct = (positions.col(order[i]) - positions.col(order[i - 1])).norm() > 0.0;
    }
  }
  bool collinear = true;
  if (n >= 3) {
    const Eigen::VectorXd c = positions.rowwise().mean();
    const Eigen::MatrixXd centred = positions.colwise() - c;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred * centred.transpose());
    const Eigen::VectorXd s = svd.singularValues();
    collinear = s.size() < 2 || s(1) <= 1e-12 * std::max(1.0, s(0));
  }
  int rank_complete = report.rank;
  if (report.infinitesimally_rigid || (distinct && !collinear)) {
    rank_complete = report.required_rank;
  } else if (distinct) {
    rank_complete = sparse_rank(
        bearing_rigidity_matrix_sparse(Graph::complete(n), positions));
  }
  report.globally_rigid = rank_complete == report.rank;  // Thm 2
  return report;
}

double rigidity_eigenvalue_sparse(const Graph& graph, const Eigen::Ref<const Bearings>& g,
                                  int iterations) {
  const int d = static_cast<int>(g.rows());
  const int n = graph.agents();
  const int size = d * n;
  if (size < d + 2) return 0.0;
  const Eigen::SparseMatrix<double> Rt = bearing_matrix_from_bearings(graph, g);
  const Eigen::SparseMatrix<double> A = Rt.transpose() * Rt;  // (14)
  const double max_diagonal = Eigen::VectorXd(A.diagonal()).maxCoeff();
  if (max_diagonal == 0.0) return 0.0;
  // A + delta I is positive definite; its eigenvectors are those of A.
  const double delta = 1e-8 * max_diagonal;
  Eigen::SparseMatrix<double> identity(size, size);
  identity.setIdentity();
  const Eigen::SparseMatrix<double> shifted = A + delta * identity;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> cholesky(shifted);
  if (cholesky.info() != Eigen::Success) return 0.0;
  // Translations 1 (x) I_d are exact null vectors of A: project them out of every iterate.
  auto deflate = [&](Eigen::MatrixXd& X) {
    for (int a = 0; a < d; ++a) {
      for (int c = 0; c < X.cols(); ++c) {
        double mean = 0.0;
        for (int i = 0; i < n; ++i) mean += X(d * i + a, c);
        mean /= n;
        for (int i = 0; i < n; ++i) X(d * i + a, c) -= mean;
      }
    }
  };
  const int block = std::min(4, size - d);
  std::mt19937 rng(12345);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd X(size, block);
  for (int i = 0; i < X.size(); ++i) X.data()[i] = normal(rng);
  Eigen::VectorXd ritz;
  for (int it = 0; it < iterations; ++it) {
    deflate(X);
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(X);
    const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(size, block);
    // Rayleigh-Ritz on span(Q).
    const Eigen::MatrixXd H = Q.transpose() * (A * Q);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (H + H.transpose()));
    ritz = eig.eigenvalues();
    X = cholesky.solve(Q * eig.eigenvectors());
  }
  const double tol = 1e-9 * std::max(1.0, max_diagonal);
  if (ritz.size() < 2 || ritz(0) > tol) return 0.0;  // no scaling null vector: infeasible
  return ritz(1) > tol ? ritz(1) : 0.0;
}

}  // namespace sextant
