#pragma once
// Everything `sextant analyze` reports about a framework G(p*), in one place: the rank tests of
// Zhao & Zelazo (Thm 2, 4, 11), the rigid components of Tron et al. (Thm 10, Cor 11) and the
// edges to add (Prop 13). Pure mathematics; the CLI only prints it.

#include <nlohmann/json.hpp>
#include <string>

#include "sextant/rigidity/components.h"
#include "sextant/rigidity/enforcement.h"
#include "sextant/geometry/graph.h"
#include "sextant/rigidity/rigidity.h"

namespace sextant {

struct AnalysisOptions {
  EnforcementOptions enforcement;  // enforcement.components is used for the components too
  bool suggest = true;
  int dense_rank_limit = 120;      // dense SVD rank tests (incl. R^K) while d n <= this
  int suggest_agent_limit = 5000;  // no suggestions beyond (the greedy is quadratic in k_L)
  bool components = true;          // false: rigid components only when not rigid
  /// Sparse path: try the certificate of certificate.h before any factorisation, and the exact
  /// rank of exact_rank.h where the factorisation is predicted above `exact_flop_threshold`
  /// flops (false: the algebraic path alone, as before either existed; for comparisons).
  bool certificate = true;
  double exact_flop_threshold = 1e10;
  /// false: lambda_{d+2} is not computed when the certificate decided the rank (the launch
  /// gate needs the rank test only); it is then null with the reason.
  bool eigenvalue = true;
};

struct FrameworkAnalysis {
  RigidityReport rigidity;  // rank, required_rank, infinitesimally/globally rigid, eigenvalue
  ComponentAnalysis components;
  Enforcement enforcement;
  int connected_components = 0;
  bool sparse = false;                 // rank by sparse QR
  bool suggestions_computed = false;
  std::string note;                    // why suggestions are missing, if they are
};

FrameworkAnalysis analyze_framework(const Graph& graph,
                                    const Eigen::Ref<const Configuration>& positions,
                                    const Eigen::Ref<const Bearings>& bearings,
                                    const AnalysisOptions& options = {});

/// The JSON object of `sextant analyze --json` (docs/rigidity.md), plus compatible extras.
/// `rigidity_eigenvalue` is lambda_{d+2} (Thm 11): positive when rigid, 0 when not, and null
/// beside "rigid" only when it could not be resolved, with `rigidity_eigenvalue_unresolved`
/// saying why.
nlohmann::json analysis_json(const FrameworkAnalysis& analysis);

/// A readable multi-line report: verdict, rank and deficiency, components, edges to add.
std::string analysis_report(const FrameworkAnalysis& analysis, const Graph& graph);

}  // namespace sextant
