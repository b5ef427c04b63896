#pragma once
// Rank and null spaces of large sparse matrices by SuiteSparseQR's rank-revealing multifrontal
// QR (Davis, ACM TOMS 38(1), 2011), so that the rank test of Zhao & Zelazo Thm 4 and the null
// space of Tron et al. (25) scale to 10^5 agents where a dense SVD (cubic) cannot.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>

#include "sextant/geometry/graph.h"
#include "sextant/rigidity/exact_rank.h"
#include "sextant/rigidity/rigidity.h"

namespace sextant {

/// Default pivot tolerance of SuiteSparseQR (as in MATLAB's spqr): 20 (rows + cols) eps times
/// the largest column norm.
double default_sparse_tolerance(const Eigen::SparseMatrix<double>& A);

/// Numerical rank of A by rank-revealing sparse QR; a negative tolerance means the default.
int sparse_rank(const Eigen::SparseMatrix<double>& A, double tolerance = -1.0);

/// An orthonormal basis (cols x k) of the null space of A by sparse QR: with A E = Q R and R in
/// (squeezed) upper-trapezoidal form, each free column f of R gives the null vector
/// E [-R_p^{-1} R_f; e_f]; null vectors of a numerically singular R_p that the QR's rank
/// heuristic kept are added by inverse iteration; the k vectors are orthonormalised (dense).
Eigen::MatrixXd sparse_null_space(const Eigen::SparseMatrix<double>& A, double tolerance = -1.0);

/// Rank test of Zhao & Zelazo Thm 4 and the global test of Thm 2 with the sparse bearing
/// matrix R~ = diag(P_g) H-bar (Remark 2: the null space of R(p) of Lemma 2, (5), without its
/// 1 / |e_k| weights). rank R^K, over the pairs of agents at distinct positions as in
/// complete_graph_rank, is dn - d - 1 when those positions are not all on one line (see the
/// argument in the code), whether or not some agents share a position; otherwise it is
/// computed. The rank of R~ is certified as dn - d - 1 by lambda_{d+2} of R~^T R~ (sparse
/// Cholesky and inverse iteration, as in rigidity_eigenvalue_sparse) when that converged and is
/// clearly positive, and otherwise computed by the rank-revealing QR (sparse_rank).
/// `rigidity_eigenvalue` is 0 when not rigid and lambda_{d+2} for the bearings of `positions`
/// when rigid, or NaN with `rigidity_eigenvalue_unresolved` saying why when the inverse
/// iteration could not resolve it.
struct SparseRigidityOptions {
  /// Try the certificate of certificate.h first; when it covers every agent the rank is
  /// dn - d - 1 without a factorisation (and globally rigid, Thm 5).
  bool certificate = true;
  /// Compute lambda_{d+2} (Thm 11) when the certificate decided the rank; false leaves it NaN
  /// with the reason (the launch gate asks for the rank test only).
  bool eigenvalue = true;
  /// On a certified framework lambda_{d+2} comes from the inverse iteration of
  /// rigidity_eigenvalue_sparse (the value the uncertified path reports) only while CHOLMOD's
  /// symbolic analysis predicts at most this many flops for the factorisation plus 60 block
  /// solves; above, Lanczos gives an upper bound and its residual instead.
  double cholesky_flop_limit = 1e11;
  /// When the certificate is on and does not cover every agent, and CHOLMOD predicts more than
  /// this many flops for the factorisation of the algebraic path, the rank is first tried
  /// exactly over F_p (exact_rank.h; `exact` bounds its work): where the factor fills in, that
  /// is cheaper than the Cholesky and the QR, and it is exact. 1e10 flops take a few seconds.
  double exact_flop_threshold = 1e10;
  ExactRankOptions exact;
};

RigidityReport analyze_rigidity_sparse(const Graph& graph,
                                       const Eigen::Ref<const Configuration>& positions,
                                       const SparseRigidityOptions& options = {});

/// lambda_{d+2} of R~^T R~ (Zhao & Zelazo Thm 11) without forming it densely: inverse subspace
/// iteration on R~^T R~ + delta I with the translations 1 (x) I_d (exact null vectors)
/// projected out, factored once by sparse Cholesky, Rayleigh-Ritz through R~ Q. The smallest
/// eigenvalue left is the scaling direction p (0 for feasible bearings); the next one is
/// lambda_{d+2}. Returns 0 when the bearings are infeasible or when its Ritz value (an upper
/// bound) is at most the rank tolerance squared (not rigid); otherwise the converged Ritz value,
/// or NaN when it did not converge, with the reason in `unresolved` if given.
double rigidity_eigenvalue_sparse(const Graph& graph, const Eigen::Ref<const Bearings>& g,
                                  int iterations = 60, std::string* unresolved = nullptr);

}  // namespace sextant
