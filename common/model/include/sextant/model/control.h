#pragma once
// The bearing-only control laws of Zhao & Zelazo, each a pure function of one agent's local
// measurements. Nothing here knows the world frame unless the law is the global one.

#include <Eigen/Core>
#include <array>
#include <vector>

namespace sextant {

enum class Law {
  kGlobal,     // law (8): bearings in a common (global) frame; no attitude control
  kFrameless,  // law (19): body-frame bearings and relative orientations; SO(3) or SO(2)
};

const char* law_name(Law law);
/// Every law, in the order files and messages list them.
inline constexpr std::array<Law, 2> kLaws = {Law::kFrameless, Law::kGlobal};

/// What agent i senses of one neighbour j, all in agent i's own body frame B_i.
struct NeighbourMeasurement {
  int neighbour = -1;
  Eigen::VectorXd g_B;     // g_ij expressed in B_i: R_W_Bi^T (p_j - p_i) / |p_j - p_i|
  Eigen::MatrixXd R_B_Bj;  // relative orientation Q_i^T Q_j = R_Bi_Bj
};

/// The target bearing g*_ij of agent i towards neighbour j (in the frame the law uses).
struct TargetBearing {
  int neighbour = -1;
  Eigen::VectorXd g_star;
};

/// Body-frame twist: linear velocity v (size d) and angular velocity w (size 3 in 3-D, 1 in
/// 2-D; empty for the global law).
struct Twist {
  Eigen::VectorXd v;
  Eigen::VectorXd w;
};

struct Gains {
  double position = 1.0;
  double orientation = 1.0;
};

/// The intermediate values of a law evaluation, kept between calls so that evaluating a law
/// with a workspace allocates nothing once they have their sizes (the first call of a
/// dimension). One per thread of evaluation; it holds nothing from one call to the next.
struct LawWorkspace {
  Eigen::VectorXd sum;        // the sum over neighbours of (8) or (19a)
  Eigen::MatrixXd W;          // the sum over neighbours of (19b)
  Eigen::VectorXd y;          // (I + Q_i^T Q_j) g*_ij of (19a); for (8), g_ij in the common frame
  Eigen::VectorXd projected;  // one term of the sum: P(g_ij^b) y, or P(g_ij) g*_ij
  Eigen::VectorXd v_W;        // the world-frame command of law (8)
};

/// Law (8): v_i = -k sum_j P(g_ij) g*_ij, with g_ij and g*_ij in the common frame. Any d >= 2.
/// `targets[k]` belongs to `g_ij[k]`; `g_ij` holds vectors only (global frame). The same code
/// as evaluate_law's kGlobal, which first rotates body-frame bearings into the common frame.
Eigen::VectorXd law_global(const std::vector<Eigen::VectorXd>& g_ij,
                           const std::vector<TargetBearing>& targets, double gain);

/// Law (19) in 3-D, and its planar analogue with SO(2) in 2-D:
///   v_i^b     = -k   sum_j P(g_ij^b) (I + Q_i^T Q_j) g*_ij          (19a)
///   [w_i^b]_x = -k_w sum_j (Q_j^T Q_i - Q_i^T Q_j)                   (19b)
/// `targets[k]` belongs to `measurements[k]` (same neighbour).
Twist law_frameless(const std::vector<NeighbourMeasurement>& measurements,
                    const std::vector<TargetBearing>& targets, const Gains& gains);
/// law_frameless written into `twist` with its intermediate values in `workspace`.
void law_frameless(const std::vector<NeighbourMeasurement>& measurements,
                   const std::vector<TargetBearing>& targets, const Gains& gains,
                   LawWorkspace& workspace, Twist& twist);

/// Evaluates the agent's law: for kFrameless, law (19) on the measurements; for kGlobal,
/// law (8) on the bearings rotated by the agent's compass R_W_B (its known attitude in the
/// global frame), answering in the body frame with w empty (no attitude control).
Twist evaluate_law(Law law, const std::vector<NeighbourMeasurement>& measurements,
                   const std::vector<TargetBearing>& targets, const Gains& gains,
                   const Eigen::Ref<const Eigen::MatrixXd>& R_W_B);
/// evaluate_law written into `twist` with its intermediate values in `workspace`.
void evaluate_law(Law law, const std::vector<NeighbourMeasurement>& measurements,
                  const std::vector<TargetBearing>& targets, const Gains& gains,
                  const Eigen::Ref<const Eigen::MatrixXd>& R_W_B, LawWorkspace& workspace,
                  Twist& twist);

}  // namespace sextant
