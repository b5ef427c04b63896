#include "sextant/model/control.h"

#include "sextant/base/error.h"
#include "sextant/geometry/geometry.h"

namespace sextant {

const char* law_name(Law law) { return law == Law::kGlobal ? "global" : "frameless"; }

namespace {

/// Zhao & Zelazo (8): v_W = -k sum_j P(g_ij) g*_ij, into `v_W`, the one place the law is
/// written. `bearing(k)` gives term k's g_ij in the common frame (a reference valid until the
/// next call); the sum and each projected term use `workspace`.
template <class BearingInCommonFrame>
void law_global_sum(size_t terms, const BearingInCommonFrame& bearing,
                    const std::vector<TargetBearing>& targets, double gain, LawWorkspace& workspace,
                    Eigen::VectorXd& v_W) {
  SEXTANT_DEMAND(terms == targets.size() && terms > 0);
  Eigen::VectorXd& v = workspace.sum;
  v.setZero(targets.front().g_star.size());
  workspace.projected.resize(v.size());
  for (size_t k = 0; k < terms; ++k) {
    project(bearing(k), targets[k].g_star, workspace.projected);
    v -= workspace.projected;  // Zhao & Zelazo (8): -sum P_gij g*_ij
  }
  v_W = gain * v;
}

}  // namespace

Eigen::VectorXd law_global(const std::vector<Eigen::VectorXd>& g_ij,
                           const std::vector<TargetBearing>& targets, double gain) {
  LawWorkspace workspace;
  Eigen::VectorXd v_W;
  law_global_sum(
      g_ij.size(), [&](size_t k) -> const Eigen::VectorXd& { return g_ij[k]; }, targets, gain,
      workspace, v_W);
  return v_W;
}

Twist law_frameless(const std::vector<NeighbourMeasurement>& measurements,
                    const std::vector<TargetBearing>& targets, const Gains& gains) {
  LawWorkspace workspace;
  Twist twist;
  law_frameless(measurements, targets, gains, workspace, twist);
  return twist;
}

void law_frameless(const std::vector<NeighbourMeasurement>& measurements,
                   const std::vector<TargetBearing>& targets, const Gains& gains,
                   LawWorkspace& workspace, Twist& twist) {
  SEXTANT_DEMAND(measurements.size() == targets.size() && !measurements.empty());
  const int d = static_cast<int>(measurements.front().g_B.size());
  Eigen::VectorXd& v = workspace.sum;
  Eigen::MatrixXd& W = workspace.W;
  v.setZero(d);
  W.setZero(d, d);
  workspace.projected.resize(d);
  for (size_t k = 0; k < measurements.size(); ++k) {
    const NeighbourMeasurement& m = measurements[k];
    const Eigen::VectorXd& g_star = targets[k].g_star;
    SEXTANT_DEMAND(m.neighbour == targets[k].neighbour);
    // (19a): -P(g_ij^b) (I + Q_i^T Q_j) g*_ij.
    workspace.y.noalias() = g_star + m.R_B_Bj * g_star;
    project(m.g_B, workspace.y, workspace.projected);
    v -= workspace.projected;
    // (19b): -(Q_j^T Q_i - Q_i^T Q_j) = -(R_B_Bj^T - R_B_Bj).
    W -= m.R_B_Bj.transpose() - m.R_B_Bj;
  }
  twist.v = gains.position * v;
  twist.w.resize(twist_dimension(d));
  skew_coordinates(W, twist.w);
  twist.w *= gains.orientation;
}

Twist evaluate_law(Law law, const std::vector<NeighbourMeasurement>& measurements,
                   const std::vector<TargetBearing>& targets, const Gains& gains,
                   const Eigen::Ref<const Eigen::MatrixXd>& R_W_B) {
  LawWorkspace workspace;
  Twist twist;
  evaluate_law(law, measurements, targets, gains, R_W_B, workspace, twist);
  return twist;
}

void evaluate_law(Law law, const std::vector<NeighbourMeasurement>& measurements,
                  const std::vector<TargetBearing>& targets, const Gains& gains,
                  const Eigen::Ref<const Eigen::MatrixXd>& R_W_B, LawWorkspace& workspace,
                  Twist& twist) {
  if (law == Law::kFrameless) {
    law_frameless(measurements, targets, gains, workspace, twist);
    return;
  }
  // Law (8) on the bearings rotated into the common frame, one at a time.
  law_global_sum(
      measurements.size(),
      [&](size_t k) -> const Eigen::VectorXd& {
        workspace.y.noalias() = R_W_B * measurements[k].g_B;  // g_ij in the common frame
        return workspace.y;
      },
      targets, gains.position, workspace, workspace.v_W);
  // The body-frame command of the world-frame law (8).
  twist.v.noalias() = R_W_B.transpose() * workspace.v_W;
  twist.w.resize(0);  // law (8) has no attitude control (any d >= 2).
}

}  // namespace sextant
