#include "sparse_rank.h"

#include <Eigen/CholmodSupport>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SPQRSupport>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "sextant/base/error.h"
#include "sextant/rigidity/certificate.h"
#include "sextant/rigidity/exact_rank.h"

namespace sextant {

namespace {

using SpqrMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;

// Fill-reducing column ordering: SuiteSparseQR's default (COLAMD) is fine on 2-D frameworks,
// but on 3-D ones (separators of size n^(2/3)) it fills in badly; nested dissection by METIS on
// A^T A keeps the fronts small. The ordering changes neither the rank nor the null space, only
// the cost, so small matrices keep the default.
constexpr Eigen::Index kMetisColumns = 3000;

void factor(Eigen::SPQR<SpqrMatrix>& qr, const Eigen::SparseMatrix<double>& A, double tolerance) {
  if (tolerance >= 0.0) qr.setPivotThreshold(tolerance);
  if (A.cols() >= kMetisColumns) qr.setSPQROrdering(SPQR_ORDERING_METIS);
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

namespace {

struct QrNullSpace {
  Eigen::Index rank = 0;
  Eigen::MatrixXd basis;  // cols x (cols - rank), orthonormal (only when asked for)
};

// Rank and null space of A by SuiteSparseQR, made robust. The multifrontal QR detects rank by
// Heath's heuristic, which can keep a pivot column whose R_p is nevertheless numerically
// singular (seen: a singular value 7e-16 beside 0.7 went unnoticed). So the triangular R_p is
// checked by inverse subspace iteration, X <- R_p^{-1} R_p^{-T} X, which converges to its
// smallest right singular vectors in a few steps when there is a gap; every one whose
// singular value is at most the tolerance is one more null vector (x_p, 0) of R E^T.
QrNullSpace qr_null_space(const Eigen::SparseMatrix<double>& A, double tolerance, bool want_basis) {
  QrNullSpace out;
  const Eigen::Index n = A.cols();
  if (A.rows() == 0 || A.nonZeros() == 0) {
    if (want_basis) out.basis = Eigen::MatrixXd::Identity(n, n);
    return out;
  }
  const double tol = tolerance >= 0.0 ? tolerance : default_sparse_tolerance(A);
  Eigen::SPQR<SpqrMatrix> qr;
  factor(qr, A, tol);
  const Eigen::Index claimed = qr.rank();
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
      if (it.row() < claimed && it.value() != 0.0) {
        lowest = std::max<Eigen::Index>(lowest, it.row());
      }
    }
    if (row < claimed && lowest == row) {
      pivots.push_back(c);
      ++row;
    } else {
      free_columns.push_back(c);
    }
  }
  SEXTANT_DEMAND(static_cast<Eigen::Index>(pivots.size()) == claimed);
  const Eigen::Index r = claimed;
  std::vector<Eigen::Index> pivot_slot(R.cols(), -1);
  for (Eigen::Index s = 0; s < r; ++s) pivot_slot[pivots[s]] = s;
  std::vector<Eigen::Triplet<double>> triplets;
  for (Eigen::Index c = 0; c < R.cols(); ++c) {
    if (pivot_slot[c] < 0) continue;
    for (SpqrMatrix::InnerIterator it(R, c); it; ++it) {
      if (it.row() < r) triplets.emplace_back(it.row(), pivot_slot[c], it.value());
    }
  }
  Eigen::SparseMatrix<double> Rp(r, r);
  Rp.setFromTriplets(triplets.begin(), triplets.end());
  const Eigen::SparseMatrix<double> RpT = Rp.transpose();

  // Missed null vectors of R_p.
  Eigen::MatrixXd missed(r, 0);
  if (r > 0) {
    std::mt19937 rng(7);
    std::normal_distribution<double> normal;
    Eigen::Index block = std::min<Eigen::Index>(r, 4);
    while (true) {
      Eigen::MatrixXd X(r, block);
      for (Eigen::Index i = 0; i < X.size(); ++i) X.data()[i] = normal(rng);
      for (int it = 0; it < 6; ++it) {
        X = RpT.triangularView<Eigen::Lower>().solve(X);
        X = Rp.triangularView<Eigen::Upper>().solve(X);
        Eigen::HouseholderQR<Eigen::MatrixXd> orth(X);
        X = orth.householderQ() * Eigen::MatrixXd::Identity(r, block);
      }
      const Eigen::MatrixXd S = Rp * X;
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(S, Eigen::ComputeThinV);
      const Eigen::VectorXd& sigma = svd.singularValues();  // descending
      Eigen::Index count = 0;
      while (count < sigma.size() && sigma(sigma.size() - 1 - count) <= tol) ++count;
      if (count < block || block == r) {
        missed = X * svd.matrixV().rightCols(count);
        break;
      }
      block = std::min<Eigen::Index>(r, 2 * block);
    }
  }
  out.rank = r - missed.cols();
  if (!want_basis) return out;
  if (missed.cols() > 0) {
    // Solving with the numerically singular R_p would swamp the null vectors in rounding
    // error. Declare the pivot columns that carry the missed null vectors free (column-pivoted
    // QR of the missed vectors picks them), factor the remaining live columns again (now of
    // full rank) and complete each free column by least squares on them.
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> select(missed.transpose());
    std::vector<bool> moved(r, false);
    for (Eigen::Index q = 0; q < missed.cols(); ++q) {
      moved[select.colsPermutation().indices()(q)] = true;
    }
    std::vector<Eigen::Index> live;
    for (Eigen::Index s = 0; s < r; ++s) {
      (moved[s] ? free_columns : live).push_back(pivots[s]);
    }
    std::vector<Eigen::Triplet<double>> live_triplets;
    for (size_t c = 0; c < live.size(); ++c) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(A, E(live[c])); it; ++it) {
        live_triplets.emplace_back(it.row(), static_cast<Eigen::Index>(c), it.value());
      }
    }
    Eigen::SparseMatrix<double> A_live(A.rows(), static_cast<Eigen::Index>(live.size()));
    A_live.setFromTriplets(live_triplets.begin(), live_triplets.end());
    Eigen::SPQR<SpqrMatrix> qr_live;
    factor(qr_live, A_live, tol);
    Eigen::MatrixXd N = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(free_columns.size()));
    for (size_t f = 0; f < free_columns.size(); ++f) {
      const Eigen::VectorXd b = -Eigen::VectorXd(A.col(E(free_columns[f])));
      const Eigen::VectorXd x = qr_live.solve(b);
      for (size_t c = 0; c < live.size(); ++c) N(E(live[c]), f) = x(c);
      N(E(free_columns[f]), f) = 1.0;
    }
    Eigen::HouseholderQR<Eigen::MatrixXd> orth(N);
    out.basis = orth.householderQ() * Eigen::MatrixXd::Identity(n, N.cols());
    return out;
  }
  const Eigen::Index k = static_cast<Eigen::Index>(free_columns.size());
  if (k == 0) {
    out.basis = Eigen::MatrixXd(n, 0);
    return out;
  }
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(n, k);
  {
    Eigen::MatrixXd Rf = Eigen::MatrixXd::Zero(r, k);
    for (Eigen::Index f = 0; f < k; ++f) {
      for (SpqrMatrix::InnerIterator it(R, free_columns[f]); it; ++it) {
        if (it.row() < r) Rf(it.row(), f) = it.value();
      }
    }
    const Eigen::MatrixXd X = Rp.triangularView<Eigen::Upper>().solve(-Rf);
    for (Eigen::Index f = 0; f < k; ++f) {
      for (Eigen::Index s = 0; s < r; ++s) N(E(pivots[s]), f) = X(s, f);
      N(E(free_columns[f]), f) = 1.0;
    }
  }
  Eigen::HouseholderQR<Eigen::MatrixXd> orth(N);
  out.basis = orth.householderQ() * Eigen::MatrixXd::Identity(n, k);
  return out;
}

}  // namespace

namespace {

// The two smallest eigenvalues of R~^T R~ after the translations, by inverse subspace iteration
// (see rigidity_eigenvalue_sparse): `scaling` belongs to the scaling direction p (0 when the
// bearings are feasible), `lambda` is lambda_{d+2}. Rayleigh-Ritz values bound the eigenvalues
// they approximate from above (Courant-Fischer: the Ritz vectors are orthogonal to the
// translations, exact null vectors), and with a random start and the shift delta the iteration
// converges to the smallest ones. `ok` is false when nothing was computed; `converged` says
// that the Ritz value of lambda_{d+2} has settled.
struct LowSpectrum {
  bool ok = false;
  bool converged = false;
  double scaling = 0.0;
  double lambda = 0.0;
  double tolerance = 0.0;  // below it an eigenvalue counts as 0
  int iterations = 0;
  bool too_expensive = false;  // the predicted cost exceeded the flop limit: nothing computed
  double predicted_flops = 0.0;
};

// `flop_limit`: skip (too_expensive) when CHOLMOD's symbolic analysis predicts more flops for
// the factorisation and `iterations` solves with a block of 4.
LowSpectrum low_spectrum(const Eigen::SparseMatrix<double>& Rt, int d, int iterations,
                         double flop_limit = std::numeric_limits<double>::infinity()) {
  LowSpectrum out;
  const int size = static_cast<int>(Rt.cols());
  const int n = size / d;
  if (size < d + 2) return out;
  const Eigen::SparseMatrix<double> A = Rt.transpose() * Rt;  // (14)
  const double max_diagonal = Eigen::VectorXd(A.diagonal()).maxCoeff();
  if (max_diagonal == 0.0) return out;
  out.tolerance = kEigenvalueTolerance * std::max(1.0, max_diagonal);
  // A + delta I is positive definite; its eigenvectors are those of A. The iteration converges
  // at the rate (lambda_{d+2} + delta) / (lambda_{d+5} + delta), so delta must stay below the
  // small eigenvalues it is to separate: lambda_{d+2} of rigid frameworks of 10^3 random agents
  // is 1e-16..1e-11 (a shift of 1e-8 max diag left it 10^2..10^4 times too large after 60
  // steps).
  // 1e-12 max diag is still far above the rounding of A (eps |A|); should the factorisation find
  // A + delta I not positive definite all the same, delta grows.
  Eigen::SparseMatrix<double> identity(size, size);
  identity.setIdentity();
  // Supernodal CHOLMOD (AMD, or METIS when AMD fills in, as on 3-D frameworks).
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> cholesky;
  cholesky.analyzePattern(A + identity);  // the pattern of A + delta I for every delta
  // cholmod_analyze leaves the flop count of the factorisation and nnz(L) in the common block;
  // each block solve costs 2 x 2 x 4 flops per entry of L.
  out.predicted_flops = cholesky.cholmod().fl + 16.0 * iterations * cholesky.cholmod().lnz;
  if (out.predicted_flops > flop_limit) {
    out.too_expensive = true;
    return out;
  }
  for (double delta = 1e-12 * max_diagonal;; delta *= 1e3) {
    cholesky.factorize(A + delta * identity);
    if (cholesky.info() == Eigen::Success) break;
    if (delta > 1e-6 * max_diagonal) return out;
  }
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
  // Rounding of |R~ q| for a unit q: each of its entries sums at most 2d products, so it is off
  // by about 2 d eps |R~|, with |R~|^2 <= the largest absolute row sum of A (Gershgorin); a Ritz
  // value lambda = |R~ q|^2 then jitters by about 2 sqrt(lambda) times that.
  double gershgorin = 0.0;
  for (int j = 0; j < A.outerSize(); ++j) {
    double sum = 0.0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, j); it; ++it) sum += std::abs(it.value());
    gershgorin = std::max(gershgorin, sum);
  }
  const double sigma_rounding =
      2.0 * d * std::numeric_limits<double>::epsilon() * std::sqrt(gershgorin);
  double previous = 0.0;
  int settled = 0;  // consecutive steps that moved the Ritz value of lambda_{d+2} by rounding only
  for (int it = 0; it < iterations; ++it) {
    deflate(X);
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(X);
    const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(size, block);
    // Rayleigh-Ritz on span(Q), with Q^T A Q formed as (R~ Q)^T (R~ Q): a small eigenvalue is
    // then resolved to about eps sigma_max sqrt(lambda) instead of eps |A| (the Rayleigh
    // quotient of A itself could not tell 1e-16 from 0).
    const Eigen::MatrixXd RtQ = Rt * Q;
    const Eigen::MatrixXd H = RtQ.transpose() * RtQ;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (H + H.transpose()));
    ritz = eig.eigenvalues();
    out.iterations = it + 1;
    if (ritz.size() < 2) break;
    const double jitter =
        std::max(1e-10 * ritz(1), 8.0 * std::sqrt(std::max(0.0, ritz(1))) * sigma_rounding);
    settled = it > 0 && std::abs(ritz(1) - previous) <= jitter ? settled + 1 : 0;
    previous = ritz(1);
    if (settled >= 3) {
      out.converged = true;
      break;
    }
    X = cholesky.solve(Q * eig.eigenvectors());
  }
  if (ritz.size() < 2) return out;
  out.ok = true;
  out.scaling = ritz(0);
  out.lambda = ritz(1);
  return out;
}

// lambda_{d+2} of a framework known to be rigid from the low spectrum: its Ritz value when it
// converged (positive, an upper bound that is tight to rounding), otherwise NaN and why.
// `rank_tolerance` is the tolerance on singular values of R~ that the rank was decided with.
double resolved_lambda(const LowSpectrum& s, double rank_tolerance, std::string& unresolved) {
  const double floor = rank_tolerance * rank_tolerance;
  if (s.ok && s.converged && s.scaling <= s.tolerance && s.lambda > floor) return s.lambda;
  std::ostringstream why;
  why << "lambda_{d+2} not resolved by inverse iteration on R~^T R~ (sparse Cholesky, "
      << s.iterations << " steps): ";
  if (!s.ok) {
    why << "the shifted matrix could not be factored";
  } else if (s.scaling > s.tolerance) {
    why << "no scaling null vector (Ritz value " << s.scaling << "), the bearings are infeasible";
  } else if (!s.converged) {
    why << "its Ritz value " << s.lambda << " (an upper bound) did not settle";
  } else {
    why << "it is at most " << s.lambda << ", not above the square " << floor
        << " of the rank tolerance: rigid by the sparse QR, at the limit of its resolution";
  }
  unresolved = why.str();
  return std::numeric_limits<double>::quiet_NaN();
}

// An upper bound on lambda_{d+2} of A = R~^T R~ for a framework known to be infinitesimally
// bearing rigid, where Null(A) = span{1 (x) e_k, p} exactly (Zhao & Zelazo Thm 4; Remark 2).
// Lanczos with full reorthogonalisation on A restricted to the complement of that null space
// (every Krylov vector is projected onto it): the smallest Ritz value theta is the Rayleigh
// quotient of a unit vector y orthogonal to Null(A), so theta >= lambda_{d+2} by
// Courant-Fischer; it is recomputed as |R~ y|^2 (resolved to eps sigma_max sqrt(theta) rather
// than eps |A|). `residual` = |A y - theta y|: some eigenvalue of A lies within it of theta,
// which is a convergence measure, not a lower bound on lambda_{d+2}.
struct LanczosBound {
  double upper = std::numeric_limits<double>::quiet_NaN();
  double residual = std::numeric_limits<double>::quiet_NaN();
  int steps = 0;
};

LanczosBound lanczos_upper_bound(const Eigen::SparseMatrix<double>& Rt,
                                 const Eigen::Ref<const Configuration>& positions) {
  LanczosBound out;
  const int d = static_cast<int>(positions.rows());
  const int n = static_cast<int>(positions.cols());
  const Eigen::Index size = static_cast<Eigen::Index>(d) * n;
  if (size <= d + 1) return out;
  // Orthonormal basis of Null(A): translations e_k (x) 1 / sqrt(n) and the centred p.
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(size, d + 1);
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < d; ++a) N(d * i + a, a) = 1.0 / std::sqrt(static_cast<double>(n));
  }
  const Eigen::VectorXd c = positions.rowwise().mean();
  for (int i = 0; i < n; ++i) N.block(d * i, d, d, 1) = positions.col(i) - c;
  N.col(d).normalize();
  auto deflate = [&](Eigen::VectorXd& v) { v -= N * (N.transpose() * v); };
  // Memory: the Krylov basis is size x steps doubles; at most about 320 MB.
  const int steps = static_cast<int>(std::min<Eigen::Index>(
      {size - d - 1, 200, std::max<Eigen::Index>(30, 40'000'000 / size)}));
  Eigen::MatrixXd V(size, steps);
  std::vector<double> alpha, beta;
  std::mt19937 rng(2024);
  std::normal_distribution<double> normal;
  Eigen::VectorXd v(size);
  for (Eigen::Index i = 0; i < size; ++i) v(i) = normal(rng);
  deflate(v);
  v.normalize();
  int k = 0;
  for (; k < steps; ++k) {
    V.col(k) = v;
    Eigen::VectorXd w = Rt.transpose() * (Rt * v);
    deflate(w);
    alpha.push_back(v.dot(w));
    // Full reorthogonalisation against the whole basis, twice ("twice is enough").
    for (int pass = 0; pass < 2; ++pass) {
      w -= V.leftCols(k + 1) * (V.leftCols(k + 1).transpose() * w);
      deflate(w);
    }
    const double b = w.norm();
    if (k + 1 == steps || b <= 1e-14 * std::abs(alpha.back())) {
      ++k;
      break;
    }
    beta.push_back(b);
    v = w / b;
  }
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(k, k);
  for (int j = 0; j < k; ++j) {
    T(j, j) = alpha[j];
    if (j + 1 < k) T(j, j + 1) = T(j + 1, j) = beta[j];
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(T);
  Eigen::VectorXd y = V.leftCols(k) * eig.eigenvectors().col(0);
  deflate(y);
  y.normalize();
  const Eigen::VectorXd Ry = Rt * y;
  out.upper = Ry.squaredNorm();
  out.residual = (Rt.transpose() * Ry - out.upper * y).norm();
  out.steps = k;
  return out;
}

// Whether the columns of `positions` lie on one line (to the tolerance of the sparse path).
bool collinear(const Eigen::Ref<const Configuration>& positions) {
  if (positions.cols() < 3) return true;
  const Eigen::VectorXd c = positions.rowwise().mean();
  const Eigen::MatrixXd centred = positions.colwise() - c;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred * centred.transpose());
  const Eigen::VectorXd s = svd.singularValues();
  return s.size() < 2 || s(1) <= 1e-12 * std::max(1.0, s(0));
}

// lambda_{d+2} (Thm 11) of a framework whose rank the certificate decided. Where the sparse
// Cholesky of R~^T R~ is cheap (CHOLMOD's symbolic analysis predicts the flops), the inverse
// iteration of the uncertified path gives the value it would have reported. Above the flop
// limit (random graphs have no small separators, so the factor fills in), the value is left
// unresolved and Lanczos gives an upper bound with its residual.
void certified_eigenvalue(const Eigen::SparseMatrix<double>& Rt,
                          const Eigen::Ref<const Configuration>& positions,
                          const SparseRigidityOptions& options, RigidityReport& report) {
  report.rigidity_eigenvalue = std::numeric_limits<double>::quiet_NaN();
  if (!options.eigenvalue) {
    report.rigidity_eigenvalue_unresolved =
        "lambda_{d+2} not computed: the rank was certified (" + report.rank_decided_by +
        ") and the eigenvalue was not asked for";
    return;
  }
  const int d = static_cast<int>(positions.rows());
  // The exact rank was tried because the factorisation was predicted above
  // exact_flop_threshold: it is not run for the eigenvalue either.
  const double limit = report.rank_decided_by == "modular"
                           ? std::min(options.cholesky_flop_limit, options.exact_flop_threshold)
                           : options.cholesky_flop_limit;
  const LowSpectrum s = low_spectrum(Rt, d, 60, limit);
  std::ostringstream why;
  if (s.too_expensive) {
    why << "lambda_{d+2} not computed exactly: the sparse Cholesky of R~^T R~ and 60 inverse "
           "iterations would take about "
        << s.predicted_flops << " flops (limit " << limit
        << "); rigidity_eigenvalue_upper_bound is a Lanczos upper bound";
  } else {
    const double lambda = resolved_lambda(s, default_sparse_tolerance(Rt), report.rigidity_eigenvalue_unresolved);
    if (!std::isnan(lambda)) {
      report.rigidity_eigenvalue = lambda;
      report.rigidity_eigenvalue_unresolved.clear();
      return;
    }
    why << report.rigidity_eigenvalue_unresolved
        << "; rigidity_eigenvalue_upper_bound is a Lanczos upper bound";
  }
  const LanczosBound bound = lanczos_upper_bound(Rt, positions);
  report.rigidity_eigenvalue_upper_bound = bound.upper;
  report.rigidity_eigenvalue_residual = bound.residual;
  why << " (" << bound.steps << " steps, residual " << bound.residual << ")";
  report.rigidity_eigenvalue_unresolved = why.str();
}

}  // namespace

int sparse_rank(const Eigen::SparseMatrix<double>& A, double tolerance) {
  return static_cast<int>(qr_null_space(A, tolerance, false).rank);
}

Eigen::MatrixXd sparse_null_space(const Eigen::SparseMatrix<double>& A, double tolerance) {
  return qr_null_space(A, tolerance, true).basis;
}

RigidityReport analyze_rigidity_sparse(const Graph& graph,
                                       const Eigen::Ref<const Configuration>& positions,
                                       const SparseRigidityOptions& options) {
  RigidityReport report;
  const int d = static_cast<int>(positions.rows());
  const int n = graph.agents();
  report.dimension = d;
  report.agents = n;
  report.edges = graph.edge_count();
  report.required_rank = required_rank(d, n);
  // R~ = diag(P_g) H-bar has the null space of R(p) (Zhao & Zelazo Remark 2) without the
  // 1 / |e_k| weights, which would tie the rank tolerance to the shortest edge.
  const Eigen::SparseMatrix<double> Rt = bearing_matrix_from_bearings(graph, bearings_of(graph, positions));
  // The certificate (vertex additions and body merges, certificate.h) proves rank dn - d - 1
  // in O(m) when it covers every agent; it proves nothing otherwise, and the algebra below
  // decides as before.
  if (options.certificate && n >= 2) {
    const RigidityCertificate certificate = certify_bearing_rigidity(graph, positions);
    if (certificate.rigid) {
      report.rank = report.required_rank;
      report.rank_decided_by = "certificate";
      report.certificate_margin = certificate.smallest_margin;
      report.infinitesimally_rigid = true;  // Thm 4
      report.globally_rigid = true;         // Thm 5
      certified_eigenvalue(Rt, positions, options, report);
      return report;
    }
  }
  // Rank dn - d - 1 means sigma_{dn-d-1}(R~) above the rank tolerance, i.e. lambda_{d+2} of
  // R~^T R~ (its square) above the tolerance squared. Sparse Cholesky of the shifted R~^T R~
  // fills in far less than the QR of R~ on 3-D frameworks, so lambda_{d+2} is computed first and
  // certifies the rank when it converged and is clearly positive (above kEigenvalueTolerance
  // max(1, max diag) and above the QR's tolerance squared). Otherwise, e.g. when not rigid, the
  // rank comes from the rank-revealing QR as before.
  // Where CHOLMOD predicts a factorisation above exact_flop_threshold (random graphs without
  // small separators, e.g. 2-D Henneberg frameworks with edge splits), the exact rank over F_p
  // (exact_rank.h) is tried first: a proof for the positions as given, in O(N nnz) work. When it
  // proves nothing the algebra below runs as before.
  bool certified = false;
  LowSpectrum s;
  if (d >= 1 && d * n >= d + 2) {
    s = low_spectrum(Rt, d, 60, options.certificate ? options.exact_flop_threshold
                                                    : std::numeric_limits<double>::infinity());
    if (s.too_expensive) {
      const ExactRankCertificate exact = certify_rank_modular(graph, positions, options.exact);
      if (exact.rigid) {
        report.rank = report.required_rank;
        report.rank_decided_by = "modular";
        report.infinitesimally_rigid = true;  // Thm 4
        report.globally_rigid = true;         // Thm 5
        certified_eigenvalue(Rt, positions, options, report);
        return report;
      }
      s = low_spectrum(Rt, d, 60);
    }
    const double tol = default_sparse_tolerance(Rt);
    if (s.ok && s.converged && s.scaling <= s.tolerance &&
        s.lambda > std::max(s.tolerance, tol * tol)) {
      report.rank = report.required_rank;
      report.rigidity_eigenvalue = s.lambda;  // = rigidity_eigenvalue_sparse(graph, bearings_of(p))
      report.rank_decided_by = "cholesky";
      certified = true;
    }
  }
  if (!certified) {
    report.rank = sparse_rank(Rt);
    report.rank_decided_by = "qr";
    // Rigid by the QR: lambda_{d+2} is positive (Thm 11) but may be too small for the
    // certificate above; it is the converged Ritz value, or NaN with the reason.
    if (report.rank == report.required_rank) {
      report.rigidity_eigenvalue =
          resolved_lambda(s, default_sparse_tolerance(Rt), report.rigidity_eigenvalue_unresolved);
    }
  }
  report.infinitesimally_rigid = report.rank == report.required_rank;  // Thm 4
  // rank R^K (Thm 2), R^K over the pairs of agents at distinct positions (a pair at one
  // position has no bearing; complete_graph_rank counts the same rows). When the distinct
  // positions are not all on one line, R^K has rank dn - d - 1: three of them off one line and
  // their bearings are rigid, every other distinct position is pinned by two non-parallel
  // bearings to them, and an agent sharing a position c with others by the bearings to two
  // positions off one line through c (there are such, or all would lie on that line). Only
  // collinear positions need the rank computed.
  int rank_complete = report.required_rank;
  if (!report.infinitesimally_rigid && collinear(positions)) {
    const Graph distinct_pairs = distinct_position_pairs(positions);
    rank_complete = sparse_rank(
        bearing_matrix_from_bearings(distinct_pairs, bearings_of(distinct_pairs, positions)));
  }
  report.globally_rigid = rank_complete == report.rank;  // Thm 2
  return report;
}

double rigidity_eigenvalue_sparse(const Graph& graph, const Eigen::Ref<const Bearings>& g,
                                  int iterations, std::string* unresolved) {
  const int d = static_cast<int>(g.rows());
  if (d * graph.agents() < d + 2) return 0.0;
  const Eigen::SparseMatrix<double> Rt = bearing_matrix_from_bearings(graph, g);
  const LowSpectrum s = low_spectrum(Rt, d, iterations);
  if (s.ok && s.scaling > s.tolerance) return 0.0;  // no scaling null vector: infeasible
  // The Ritz value bounds lambda_{d+2} from above: at or below the rank tolerance squared it is
  // 0 as far as the rank test can tell (not rigid).
  const double tol = default_sparse_tolerance(Rt);
  if (s.ok && s.lambda <= tol * tol) return 0.0;
  std::string why;
  const double lambda = resolved_lambda(s, tol, why);
  if (unresolved != nullptr) *unresolved = why;
  return lambda;
}

}  // namespace sextant
