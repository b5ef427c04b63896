#pragma once
// An exact certificate of infinitesimal bearing rigidity for the positions as given, by rank
// over a prime field (Wiedemann's black-box method), for frameworks the combinatorial
// certificate (certificate.h) does not cover and whose factorisation fills in: random 2-D
// Henneberg frameworks with edge splits, whose R~ is badly conditioned (lambda_{d+2} ~ 1e-16 at
// n = 10^3) as well as expensive to factor.
//
// Why it is a proof:
//  1. rank R(p) = rank R~ with the rows of edge k = (i, j) scaled by |e_k|^2 (nonzero):
//     |e|^2 P_g = |e|^2 I - e e^T, e = p_j - p_i (Zhao & Zelazo Lemma 2, (5)). These entries are
//     polynomials with integer coefficients in the coordinates, and every double is a dyadic
//     rational m 2^k, so the scaled matrix A has entries in Z[1/2]. In 2-D, |e|^2 I - e e^T =
//     e_perp e_perp^T with e_perp = (-e_y, e_x), so one row e_perp^T per edge spans the same rows;
//     in d >= 3 the d - 1 rows other than the largest |e_c| span the rows of |e|^2 I - e e^T
//     (rows a, b of a projector onto e_perp are dependent only if e lies in span(e_a, e_b)).
//  2. phi: Z[1/2] -> F_p (p = 2^31 - 1, odd) is a ring homomorphism, and a minor of A that is
//     nonzero mod p is nonzero over Q, so rank_Q A >= rank_Fp phi(A). Deleting columns and
//     multiplying by matrices over F_p never raises the rank either.
//  3. With d + 1 coordinates deleted (agent 0's and one of another agent) the N = dn - d - 1
//     columns left, and B = phi(A) D (square A) or A^T D1 A D2 (otherwise), D random nonsingular
//     diagonals: if B is nonsingular then rank R(p) >= N, and rank R(p) <= N always (the
//     translations and p span d + 1 dimensions of Null R, Thm 4), so rank R(p) = dn - d - 1.
//  4. B is nonsingular when the minimal polynomial of the sequence s_k = u^T B^k b,
//     k < 2N (random u, b), found by Berlekamp-Massey, has degree N and a nonzero constant term:
//     it divides the minimal polynomial of B, which has degree at most N, so the two are equal,
//     and 0 is not a root.
// Randomness (u, b, the diagonals; seeded) only decides whether the test succeeds, never what it
// proves: an unlucky draw, or a framework that is not rigid, leaves `rigid` false and proves
// nothing. Cost: 2N products with B (O(nnz A) each) and Berlekamp-Massey (O(N^2)), memory O(nnz).

#include <cstdint>
#include <string>

#include "sextant/geometry/graph.h"
#include "sextant/rigidity/rigidity.h"

namespace sextant {

struct ExactRankOptions {
  /// Skip (attempted = false) when the predicted work, 2N products with B plus Berlekamp-Massey,
  /// exceeds this many multiplications mod p (about 1 ns each here).
  double operation_limit = 2e10;
  std::uint64_t seed = 1;
};

struct ExactRankCertificate {
  bool attempted = false;  // false: too expensive or not applicable (see `why`)
  bool rigid = false;      // rank R(p) = dn - d - 1 is proved
  int order = 0;           // N, the size of B
  int sequence_degree = 0; // degree of the minimal polynomial of u^T B^k b
  bool square = false;     // B = A D (else A^T D1 A D2)
  double operations = 0.0; // predicted multiplications mod p
  std::string why;         // when not attempted or not proved
};

inline constexpr std::uint64_t kExactRankPrime = 2147483647;  // 2^31 - 1

ExactRankCertificate certify_rank_modular(const Graph& graph,
                                          const Eigen::Ref<const Configuration>& positions,
                                          const ExactRankOptions& options = {});

/// phi(x) of point 2: the residue mod 2^31 - 1 of a finite double x (a dyadic rational).
std::uint64_t residue_of(double x);

}  // namespace sextant
