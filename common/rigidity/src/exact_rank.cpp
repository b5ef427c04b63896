#include "sextant/rigidity/exact_rank.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

namespace sextant {

namespace {

constexpr std::uint64_t P = kExactRankPrime;

/// x mod p for x < 2^62 (2^31 = 1 mod p).
inline std::uint64_t reduce(std::uint64_t x) {
  x = (x & P) + (x >> 31);
  x = (x & P) + (x >> 31);
  return x >= P ? x - P : x;
}
inline std::uint64_t mul(std::uint64_t a, std::uint64_t b) { return reduce(a * b); }
/// a b folded once: congruent to a b mod p and below 2^32, so 2^31 of them sum without overflow.
inline std::uint64_t fold(std::uint64_t a, std::uint64_t b) {
  const std::uint64_t x = a * b;
  return (x & P) + (x >> 31);
}
inline std::uint64_t add(std::uint64_t a, std::uint64_t b) { return a + b >= P ? a + b - P : a + b; }
inline std::uint64_t sub(std::uint64_t a, std::uint64_t b) { return a >= b ? a - b : a + P - b; }

std::uint64_t power(std::uint64_t a, std::uint64_t e) {
  std::uint64_t r = 1;
  for (; e != 0; e >>= 1, a = mul(a, a)) {
    if (e & 1) r = mul(r, a);
  }
  return r;
}

/// A sparse matrix over F_p in compressed rows.
struct ModMatrix {
  int rows = 0;
  int cols = 0;
  std::vector<std::uint32_t> start{0};
  std::vector<std::uint32_t> col;
  std::vector<std::uint32_t> val;

  void product(const std::vector<std::uint64_t>& x, std::vector<std::uint64_t>& y) const {
    y.resize(static_cast<size_t>(rows));
    for (int r = 0; r < rows; ++r) {
      std::uint64_t acc = 0;  // rows have 2d < 2^31 entries
      for (std::uint32_t k = start[r]; k < start[r + 1]; ++k) acc += fold(val[k], x[col[k]]);
      y[static_cast<size_t>(r)] = acc % P;
    }
  }

  ModMatrix transposed() const {
    ModMatrix t;
    t.rows = cols;
    t.cols = rows;
    t.start.assign(static_cast<size_t>(cols) + 1, 0);
    for (std::uint32_t c : col) ++t.start[c + 1];
    for (int c = 0; c < cols; ++c) t.start[c + 1] += t.start[c];
    t.col.resize(col.size());
    t.val.resize(val.size());
    std::vector<std::uint32_t> next(t.start.begin(), t.start.end() - 1);
    for (int r = 0; r < rows; ++r) {
      for (std::uint32_t k = start[r]; k < start[r + 1]; ++k) {
        const std::uint32_t at = next[col[k]]++;
        t.col[at] = static_cast<std::uint32_t>(r);
        t.val[at] = val[k];
      }
    }
    return t;
  }
};

/// Length of the shortest linear recurrence of s (Berlekamp-Massey over F_p) and its
/// connection polynomial C (C[0] = 1): s_n + C[1] s_{n-1} + ... + C[L] s_{n-L} = 0.
int berlekamp_massey(const std::vector<std::uint64_t>& s, std::vector<std::uint64_t>& C) {
  const size_t len = s.size();
  C.assign(len + 1, 0);
  std::vector<std::uint64_t> B(len + 1, 0), T;
  C[0] = B[0] = 1;
  int L = 0;
  size_t shift = 1;
  std::uint64_t last = 1;
  size_t c_size = 1, b_size = 1;  // one past the last possibly nonzero coefficient
  for (size_t n = 0; n < len; ++n) {
    std::uint64_t acc = s[n];
    for (int i = 1; i <= L; ++i) acc += fold(C[static_cast<size_t>(i)], s[n - static_cast<size_t>(i)]);
    const std::uint64_t discrepancy = acc % P;
    if (discrepancy == 0) {
      ++shift;
      continue;
    }
    const std::uint64_t coef = mul(discrepancy, power(last, P - 2));
    const bool lengthen = 2 * L <= static_cast<int>(n);
    if (lengthen) T.assign(C.begin(), C.begin() + static_cast<std::ptrdiff_t>(c_size));
    for (size_t i = 0; i < b_size && i + shift <= len; ++i) {
      C[i + shift] = sub(C[i + shift], mul(coef, B[i]));
    }
    c_size = std::max(c_size, std::min(len + 1, b_size + shift));
    if (lengthen) {
      L = static_cast<int>(n) + 1 - L;
      std::fill(B.begin(), B.begin() + static_cast<std::ptrdiff_t>(b_size), 0);
      std::copy(T.begin(), T.end(), B.begin());
      b_size = T.size();
      last = discrepancy;
      shift = 1;
    } else {
      ++shift;
    }
  }
  return L;
}

}  // namespace

std::uint64_t residue_of(double x) {
  if (x == 0.0) return 0;
  int e = 0;
  const double f = std::frexp(std::fabs(x), &e);             // |x| = f 2^e, f in [0.5, 1)
  const auto m = static_cast<std::uint64_t>(std::ldexp(f, 53));  // exact: 53-bit integer
  const long k = static_cast<long>(e) - 53;                   // |x| = m 2^k
  const long k31 = ((k % 31) + 31) % 31;                      // 2^31 = 1 mod p
  const std::uint64_t r = mul(m % P, static_cast<std::uint64_t>(1) << k31);
  return x < 0 ? sub(0, r) : r;
}

ExactRankCertificate certify_rank_modular(const Graph& graph,
                                          const Eigen::Ref<const Configuration>& positions,
                                          const ExactRankOptions& options) {
  ExactRankCertificate c;
  const int d = static_cast<int>(positions.rows());
  const int n = graph.agents();
  const long N = static_cast<long>(d) * n - d - 1;
  if (d < 2 || n < 2) {
    c.why = "needs d >= 2 and two agents";
    return c;
  }
  if (!positions.allFinite()) {
    c.why = "a position is not finite";
    return c;
  }
  // Rows: one per edge in 2-D, d - 1 for d >= 3, each of 2d nonzeros; rank R <= (d - 1) m.
  const long rows = static_cast<long>(d - 1) * graph.edge_count();
  if (rows < N) {
    std::ostringstream why;
    why << "rank R <= (d - 1) m = " << rows << " < dn - d - 1 = " << N;
    c.why = why.str();
    return c;
  }
  c.order = static_cast<int>(N);
  c.square = rows == N;
  const double nnz = static_cast<double>(rows) * 2.0 * d;
  c.operations = 2.0 * N * nnz * (c.square ? 1.0 : 2.0) + 4.0 * N * static_cast<double>(N);
  if (c.operations > options.operation_limit || N > (1L << 30)) {
    std::ostringstream why;
    why << "about " << c.operations << " multiplications mod p (limit "
        << options.operation_limit << ")";
    c.why = why.str();
    return c;
  }
  // Columns: delete agent 0's coordinates and coordinate `pin` of agent `other`, where
  // p_other differs from p_0 (else the trivial motions are not pinned and B is singular).
  int other = -1, pin = 0;
  for (int i = 1; i < n && other < 0; ++i) {
    Eigen::Index a = 0;
    const double gap = (positions.col(i) - positions.col(0)).cwiseAbs().maxCoeff(&a);
    if (gap > 0.0) {
      other = i;
      pin = static_cast<int>(a);
    }
  }
  if (other < 0) {
    c.why = "every agent is at one position";
    return c;
  }
  std::vector<long> column(static_cast<size_t>(d) * n, -1);
  long next = 0;
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < d; ++a) {
      if (i == 0 || (i == other && a == pin)) continue;
      column[static_cast<size_t>(i) * d + a] = next++;
    }
  }
  std::vector<std::uint64_t> coordinate(static_cast<size_t>(d) * n);
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < d; ++a) coordinate[static_cast<size_t>(i) * d + a] = residue_of(positions(a, i));
  }
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<std::uint64_t> nonzero(1, P - 1);
  std::vector<std::uint64_t> right(static_cast<size_t>(N));  // D (square) or D2
  for (auto& x : right) x = nonzero(rng);

  ModMatrix A;
  A.rows = static_cast<int>(rows);
  A.cols = static_cast<int>(N);
  A.col.reserve(static_cast<size_t>(nnz));
  A.val.reserve(static_cast<size_t>(nnz));
  std::vector<std::uint64_t> e(static_cast<size_t>(d)), row(static_cast<size_t>(d));
  const auto emit = [&](int agent, bool negate) {
    for (int a = 0; a < d; ++a) {
      const long j = column[static_cast<size_t>(agent) * d + a];
      const std::uint64_t v = negate ? sub(0, row[static_cast<size_t>(a)]) : row[static_cast<size_t>(a)];
      if (j < 0 || v == 0) continue;
      A.col.push_back(static_cast<std::uint32_t>(j));
      // The right diagonal folds into the square case's columns.
      A.val.push_back(static_cast<std::uint32_t>(c.square ? mul(v, right[static_cast<size_t>(j)]) : v));
    }
  };
  for (const Edge& edge : graph.edges()) {
    if (positions.col(edge.tail) == positions.col(edge.head)) {
      c.why = "an edge joins two agents at one position (no bearing)";
      return c;
    }
    for (int a = 0; a < d; ++a) {
      e[static_cast<size_t>(a)] = sub(coordinate[static_cast<size_t>(edge.head) * d + a],
                                      coordinate[static_cast<size_t>(edge.tail) * d + a]);
    }
    std::uint64_t norm2 = 0;
    for (int a = 0; a < d; ++a) norm2 = add(norm2, mul(e[static_cast<size_t>(a)], e[static_cast<size_t>(a)]));
    // Rows of |e|^2 I - e e^T (point 1): e_perp in 2-D; for d >= 3 every row but that of the
    // largest |e_c| in floating point (exactly nonzero, so the rows left are independent).
    Eigen::Index largest = 0;
    (positions.col(edge.head) - positions.col(edge.tail)).cwiseAbs().maxCoeff(&largest);
    for (int r = 0; r < d; ++r) {
      if (d == 2) {
        if (r == 1) break;
        row[0] = sub(0, e[1]);
        row[1] = e[0];
      } else {
        if (r == largest) continue;
        for (int a = 0; a < d; ++a) {
          const std::uint64_t diagonal = a == r ? norm2 : 0;
          row[static_cast<size_t>(a)] =
              sub(diagonal, mul(e[static_cast<size_t>(r)], e[static_cast<size_t>(a)]));
        }
      }
      emit(edge.head, false);
      emit(edge.tail, true);
      A.start.push_back(static_cast<std::uint32_t>(A.col.size()));
    }
  }
  A.rows = static_cast<int>(A.start.size() - 1);

  // s_{j+k} = ((B^T)^j u)^T (B^k b): v_k = B^k b and w_k = (B^T)^k u, k <= N, give the 2N
  // terms s_{2k} = w_k . v_k and s_{2k+1} = w_k . v_{k+1} in N products with B and N with B^T,
  // computed on two threads in chunks of kChunk steps (the same numbers as one thread).
  // B = A D2 (square; D2 folded into A) or A^T D1 A D2; B^T = D2 A^T or D2 A^T D1 A.
  const ModMatrix At = A.transposed();
  std::vector<std::uint64_t> left;  // D1
  if (!c.square) {
    left.resize(static_cast<size_t>(A.rows));
    for (auto& x : left) x = nonzero(rng);
  }
  const size_t width = static_cast<size_t>(N);
  const auto times = [](std::vector<std::uint64_t>& x, const std::vector<std::uint64_t>& diagonal) {
    for (size_t j = 0; j < x.size(); ++j) x[j] = mul(x[j], diagonal[j]);
  };
  // x <- B x or B^T x, with scratch vectors of the caller's thread.
  const auto apply = [&](bool transpose, std::vector<std::uint64_t>& x, std::vector<std::uint64_t>& y,
                         std::vector<std::uint64_t>& w) {
    if (c.square) {
      (transpose ? At : A).product(x, w);  // A holds A D2, so At is B^T
    } else if (!transpose) {
      times(x, right);
      A.product(x, y);
      times(y, left);
      At.product(y, w);
    } else {
      A.product(x, y);
      times(y, left);
      At.product(y, w);
      times(w, right);
    }
    x.swap(w);
  };
  constexpr size_t kChunk = 32;
  std::vector<std::vector<std::uint64_t>> vs(kChunk + 1, std::vector<std::uint64_t>(width));
  std::vector<std::vector<std::uint64_t>> ws(kChunk + 1, std::vector<std::uint64_t>(width));
  for (size_t j = 0; j < width; ++j) {
    vs[0][j] = nonzero(rng);  // b
    ws[0][j] = nonzero(rng);  // u
  }
  const auto dot = [&](const std::vector<std::uint64_t>& a, const std::vector<std::uint64_t>& b) {
    std::uint64_t acc = 0;  // N < 2^30 folded terms
    for (size_t j = 0; j < width; ++j) acc += fold(a[j], b[j]);
    return acc % P;
  };
  std::vector<std::uint64_t> s(2 * width);
  for (size_t t = 0; t < width; t += kChunk) {
    const size_t steps = std::min(kChunk, width - t);
    // vs[0] = v_t, ws[0] = w_t on entry; fill vs[1..steps] and ws[1..steps].
    std::thread forward([&] {
      std::vector<std::uint64_t> x = vs[0], y, w;
      for (size_t k = 1; k <= steps; ++k) {
        apply(false, x, y, w);
        vs[k] = x;
      }
    });
    {
      std::vector<std::uint64_t> x = ws[0], y, w;
      for (size_t k = 1; k <= steps; ++k) {
        apply(true, x, y, w);
        ws[k] = x;
      }
    }
    forward.join();
    std::thread odd([&] {
      for (size_t k = 0; k < steps; ++k) s[2 * (t + k) + 1] = dot(ws[k], vs[k + 1]);
    });
    for (size_t k = 0; k < steps; ++k) s[2 * (t + k)] = dot(ws[k], vs[k]);
    odd.join();
    vs[0].swap(vs[steps]);
    ws[0].swap(ws[steps]);
  }
  std::vector<std::uint64_t> C;
  c.sequence_degree = berlekamp_massey(s, C);
  c.attempted = true;
  c.rigid = c.sequence_degree == N && C[static_cast<size_t>(N)] != 0;
  if (!c.rigid) {
    std::ostringstream why;
    why << "the minimal polynomial of u^T B^k b has degree " << c.sequence_degree << " of " << N
        << (c.sequence_degree == N ? " and the root 0" : "")
        << ": not proved (not rigid, or an unlucky draw)";
    c.why = why.str();
  }
  return c;
}

}  // namespace sextant
