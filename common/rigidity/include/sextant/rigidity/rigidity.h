#pragma once
// Bearing rigidity in arbitrary dimension (Zhao & Zelazo Sec. II).
//
// A configuration is a d x n matrix whose column i is p_i; the paper's stacked vector
// p = [p_1; ...; p_n] is its column-major storage. Bearings of an oriented graph are a d x m
// matrix whose column k is g_k = (p_j - p_i) / |p_j - p_i| for edge k = (i, j).

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <limits>
#include <string>

#include "sextant/geometry/graph.h"

namespace sextant {

using Configuration = Eigen::MatrixXd;  // d x n
using Bearings = Eigen::MatrixXd;       // d x m

/// Stacked view p in R^{dn} of a configuration (Zhao & Zelazo Sec. II).
Eigen::VectorXd stack(const Eigen::Ref<const Configuration>& positions);
Configuration unstack(const Eigen::Ref<const Eigen::VectorXd>& p, int d);

/// g_k of every edge, Zhao & Zelazo (3). Edges must have distinct endpoints in `positions`.
Bearings bearings_of(const Graph& graph, const Eigen::Ref<const Configuration>& positions);

/// R(p) = diag(P_gk / |e_k|) H-bar, Zhao & Zelazo Lemma 2, eq. (5); dm x dn.
Eigen::MatrixXd bearing_rigidity_matrix(const Graph& graph,
                                        const Eigen::Ref<const Configuration>& positions);
Eigen::SparseMatrix<double> bearing_rigidity_matrix_sparse(
    const Graph& graph, const Eigen::Ref<const Configuration>& positions);

/// R~ = diag(P_gk) H-bar built from bearings alone (Zhao & Zelazo Remark 2); same null space
/// as R(p*) when the bearings are those of p*.
Eigen::SparseMatrix<double> bearing_matrix_from_bearings(const Graph& graph,
                                                         const Eigen::Ref<const Bearings>& g);

/// R~^T R~ = H-bar^T diag(P_gk) H-bar (the matrix of Zhao & Zelazo (14)), dn x dn.
Eigen::MatrixXd bearing_laplacian(const Graph& graph, const Eigen::Ref<const Bearings>& g);

/// R_D(p) = diag(e_k^T) H-bar, the distance rigidity matrix (Zhao & Zelazo App. A).
Eigen::MatrixXd distance_rigidity_matrix(const Graph& graph,
                                         const Eigen::Ref<const Configuration>& positions);

/// Numerical rank: singular values above tolerance; a negative tolerance means
/// max(rows, cols) * eps * sigma_max.
int numerical_rank(const Eigen::Ref<const Eigen::MatrixXd>& A, double tolerance = -1.0);

/// Relative tolerance below which an eigenvalue of R~^T R~ (the matrix of (14)) counts as 0, as
/// a fraction of max(1, its largest eigenvalue or diagonal entry); used by target_formation
/// (null_dimension) and by the sparse path (the scaling null vector, and the eigenvalue that
/// certifies rank dn - d - 1, sparse_rank.cpp). Why 1e-9: a symmetric eigensolver gets an
/// eigenvalue of A only to about dn eps |A| (1e-13 |A| at dn = 10^3, 1e-12 at 10^4), so 1e-9 stays
/// clear of rounding at every framework size analysed. The price is resolution: lambda =
/// sigma^2, so it ignores singular values of R~ below about 3e-5 sigma_max. That is why ranks and
/// lambda_{d+2} itself are taken from the singular values of R~ wherever possible
/// (numerical_rank, rigidity_eigenvalue, the sparse QR), never from this tolerance alone.
inline constexpr double kEigenvalueTolerance = 1e-9;

/// dn - d - 1 (Zhao & Zelazo Thm 4(b)).
int required_rank(int d, int n);

/// rank R^K(p), the bearing rigidity matrix of the complete graph G^K (Zhao & Zelazo, before
/// Thm 1): the numerical rank (numerical_rank) of R~^K = diag(P_g) H-bar of G^K itself, which
/// has the null space of R^K (Remark 2). Not of (R~^K)^T R~^K, whose eigenvalues are the squared
/// singular values: a singular value 1e-8 sigma_max would fall below the rank tolerance there.
/// Pairs of agents at the same position have no bearing and give no rows.
int complete_graph_rank(const Eigen::Ref<const Configuration>& positions);

/// The complete graph G^K without the pairs of agents at one position (they have no bearing):
/// the rows of R^K that Thm 2 compares, for the dense and the sparse analysis alike.
Graph distinct_position_pairs(const Eigen::Ref<const Configuration>& positions);

struct RigidityReport {
  int dimension = 0;
  int agents = 0;
  int edges = 0;
  int rank = 0;  // rank R~ = rank R(p) (Remark 2)
  int required_rank = 0;
  bool infinitesimally_rigid = false;  // Thm 4
  bool globally_rigid = false;         // Thm 2: rank R^K = rank R
  /// Thm 11: lambda_{d+2} of R~^T R~; positive iff infinitesimally rigid, 0 when not. NaN when
  /// the framework is rigid but lambda_{d+2} could not be resolved; then
  /// `rigidity_eigenvalue_unresolved` says why (it is empty otherwise).
  double rigidity_eigenvalue = 0.0;
  std::string rigidity_eigenvalue_unresolved;
  /// What decided the rank: "svd" (dense singular values), "certificate" (vertex additions and
  /// body merges, certificate.h: a proof, no factorisation), "modular" (the exact rank over
  /// F_p of the positions as given, exact_rank.h: a proof), "cholesky" (lambda_{d+2} of
  /// R~^T R~ by sparse Cholesky and inverse iteration) or "qr" (rank-revealing sparse QR).
  std::string rank_decided_by;
  /// "certificate" only: the smallest margin of its steps (certificate.h).
  double certificate_margin = std::numeric_limits<double>::quiet_NaN();
  /// When lambda_{d+2} is unresolved on a certified framework: an upper bound on it by Lanczos
  /// on R~^T R~ with its null space (known exactly once rigid: translations and p, Thm 4)
  /// deflated, a Rayleigh quotient of a vector orthogonal to that null space (Courant-Fischer),
  /// and the residual |A y - theta y| of that Ritz pair (some eigenvalue lies within it of the
  /// bound, not necessarily lambda_{d+2}). NaN when not computed.
  double rigidity_eigenvalue_upper_bound = std::numeric_limits<double>::quiet_NaN();
  double rigidity_eigenvalue_residual = std::numeric_limits<double>::quiet_NaN();
};

/// Rank test of Thm 4, the global test of Thm 2 and the eigenvalue of Thm 11 (dense), all from
/// the singular values of R~ = diag(P_gk) H-bar for the bearings of `positions`: the rank is
/// numerical_rank(R~) and lambda_{d+2} = sigma_{dn-d-1}(R~)^2, so a rigid framework always gets
/// a positive lambda_{d+2}.
RigidityReport analyze_rigidity(const Graph& graph,
                                const Eigen::Ref<const Configuration>& positions);

/// lambda_{d+2} of R~^T R~, R~ = diag(P_g*k) H-bar (Zhao & Zelazo Thm 11), as the square of the
/// (dn - d - 1)-th singular value of R~ (the eigenvalues of R~^T R~ are the squared singular
/// values of R~, and these are resolved to eps sigma_max, not eps sigma_max^2). 0 unless
/// numerical_rank(R~) = dn - d - 1 (not rigid, or the bearings are infeasible and only the
/// translations are left in Null(R~)).
double rigidity_eigenvalue(const Graph& graph, const Eigen::Ref<const Bearings>& g);

/// Thm 1: G(p) and G(p') are bearing equivalent iff R(p) p' = 0 ...
bool bearing_equivalent(const Graph& graph, const Eigen::Ref<const Configuration>& p,
                        const Eigen::Ref<const Configuration>& p_other, double tolerance = 1e-9);
/// ... and bearing congruent iff R^K(p) p' = 0.
bool bearing_congruent(const Eigen::Ref<const Configuration>& p,
                       const Eigen::Ref<const Configuration>& p_other, double tolerance = 1e-9);

/// Centroid p-bar and scale s of Zhao & Zelazo Sec. III-A.
Eigen::VectorXd centroid(const Eigen::Ref<const Configuration>& positions);
double scale(const Eigen::Ref<const Configuration>& positions);

struct TargetFormation {
  Configuration positions;   // p*, d x n
  double residual = 0.0;     // max_k |g_k(p*) - g*_k|: 0 for feasible bearings
  int null_dimension = 0;    // dim Null(R~); d + 1 for rigid feasible bearings
};

/// The target formation of Def. 7 from bearing constraints g* (Remark 2): the unique p* with
/// centroid `centroid`, scale `scale` and bearings g*. The sign of alpha is fixed by comparing
/// q_j - q_i with g*_ij. Requires infinitesimal rigidity for uniqueness; `residual` tells
/// whether g* is feasible.
TargetFormation target_formation(const Graph& graph, const Eigen::Ref<const Bearings>& g_star,
                                 const Eigen::Ref<const Eigen::VectorXd>& centroid, double scale);

}  // namespace sextant
