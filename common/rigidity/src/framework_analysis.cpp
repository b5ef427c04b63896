#include "sextant/rigidity/framework_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "sparse_rank.h"

namespace sextant {

namespace {

bool pairwise_distinct(const Eigen::Ref<const Configuration>& p) {
  const Eigen::Index n = p.cols();
  std::vector<Eigen::Index> order(n);
  for (Eigen::Index i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    for (Eigen::Index r = 0; r < p.rows(); ++r) {
      if (p(r, a) != p(r, b)) return p(r, a) < p(r, b);
    }
    return false;
  });
  for (Eigen::Index i = 1; i < n; ++i) {
    if ((p.col(order[i]) - p.col(order[i - 1])).norm() == 0.0) return false;
  }
  return true;
}

std::string list(const std::vector<int>& v) {
  std::ostringstream out;
  out << "[";
  for (size_t i = 0; i < v.size(); ++i) out << (i ? ", " : "") << v[i];
  return out.str() + "]";
}

// The components of an infinitesimally rigid framework (Tron et al. Sec. V-B): one block (a
// certified framework is 2-connected: each vertex addition joins two agents already in), null
// space spanned by the edge lengths (the scales lambda_k = |e_k| solve (13) exactly), one set.
ComponentAnalysis whole_graph_component(const Graph& graph,
                                        const Eigen::Ref<const Configuration>& positions) {
  ComponentAnalysis c;
  const int m = graph.edge_count();
  BlockNullSpace block;
  block.edges.resize(m);
  block.basis.resize(m, 1);
  for (int k = 0; k < m; ++k) {
    block.edges[k] = k;
    block.basis(k, 0) =
        (positions.col(graph.edge(k).head) - positions.col(graph.edge(k).tail)).norm();
  }
  block.basis.col(0).normalize();
  block.sparse = true;
  c.null_dimension = 1;
  c.blocks.push_back(std::move(block));
  c.interdependent_sets.push_back(c.blocks[0].edges);
  c.rigid_components.push_back(c.blocks[0].edges);
  c.rigid = true;
  return c;
}

}  // namespace

FrameworkAnalysis analyze_framework(const Graph& graph,
                                    const Eigen::Ref<const Configuration>& positions,
                                    const Eigen::Ref<const Bearings>& bearings,
                                    const AnalysisOptions& options) {
  FrameworkAnalysis a;
  const int d = static_cast<int>(positions.rows());
  const int n = graph.agents();
  a.connected_components = graph.component_count();
  a.sparse = d * n > options.dense_rank_limit || !pairwise_distinct(positions);
  bool certified_same_bearings = false;
  if (a.sparse) {
    SparseRigidityOptions sparse_options;
    sparse_options.certificate = options.certificate;
    sparse_options.exact_flop_threshold = options.exact_flop_threshold;
    sparse_options.eigenvalue = options.eigenvalue;
    a.rigidity = analyze_rigidity_sparse(graph, positions, sparse_options);
    // analyze_rigidity_sparse computed lambda_{d+2} for the bearings of `positions`; it is
    // computed again only when the given bearings differ from those.
    const Bearings own = bearings_of(graph, positions);
    const bool same = bearings.rows() == own.rows() && bearings.cols() == own.cols() &&
                      bearings == own;
    certified_same_bearings = same && (a.rigidity.rank_decided_by == "certificate" ||
                                       a.rigidity.rank_decided_by == "modular");
    if (a.rigidity.infinitesimally_rigid && !same && options.eigenvalue) {
      std::string why;
      const double lambda = rigidity_eigenvalue_sparse(graph, bearings, 60, &why);
      a.rigidity.rigidity_eigenvalue = lambda;
      a.rigidity.rigidity_eigenvalue_unresolved = why;
      if (lambda == 0.0) {  // Thm 11 says positive; never report 0 beside "rigid"
        a.rigidity.rigidity_eigenvalue = std::numeric_limits<double>::quiet_NaN();
        a.rigidity.rigidity_eigenvalue_unresolved =
            "lambda_{d+2} of the given bearings is 0 to the rank tolerance although their "
            "positions are rigid";
      }
    }
  } else {
    a.rigidity = analyze_rigidity(graph, positions);
  }
  const ComponentOptions& component_options = options.enforcement.components;
  const bool default_components = component_options.method == ComponentOptions::Method::kAuto &&
                                  component_options.singular_value_threshold < 0.0 &&
                                  component_options.angle_tolerance < 0.0;
  if (certified_same_bearings && default_components) {
    // Certified infinitesimally rigid with these very bearings: null(M) is 1-D (k_L = 1 and
    // connected is Thm 4's verdict, docs/rigidity.md), so every edge is in one interdependent
    // set and one component, whatever a factorisation of C_d U would resolve numerically.
    a.components = whole_graph_component(graph, positions);
  } else if (options.components || !a.rigidity.infinitesimally_rigid) {
    a.components = analyze_components(graph, bearings, component_options);
  }
  if (!a.rigidity.infinitesimally_rigid && options.suggest) {
    if (n <= options.suggest_agent_limit) {
      a.enforcement = suggest_edges(graph, positions, options.enforcement);
      a.suggestions_computed = true;
      if (!a.enforcement.rigid) {
        a.note = "no set of new edges makes these positions rigid (degenerate, e.g. collinear)";
      }
    } else {
      a.note = "suggestions skipped: more than " + std::to_string(options.suggest_agent_limit) +
               " agents";
    }
  }
  return a;
}

nlohmann::json analysis_json(const FrameworkAnalysis& a) {
  nlohmann::json j;
  j["agents"] = a.rigidity.agents;
  j["edges"] = a.rigidity.edges;
  j["dimension"] = a.rigidity.dimension;
  j["rank"] = a.rigidity.rank;
  j["required_rank"] = a.rigidity.required_rank;
  j["infinitesimally_rigid"] = a.rigidity.infinitesimally_rigid;
  j["globally_rigid"] = a.rigidity.globally_rigid;
  // Thm 11: positive iff rigid; null (never 0) for a rigid framework whose lambda_{d+2} could
  // not be resolved, with the reason beside it.
  if (std::isnan(a.rigidity.rigidity_eigenvalue)) {
    j["rigidity_eigenvalue"] = nullptr;
    j["rigidity_eigenvalue_unresolved"] = a.rigidity.rigidity_eigenvalue_unresolved;
  } else {
    j["rigidity_eigenvalue"] = a.rigidity.rigidity_eigenvalue;
  }
  j["rigid_components"] = a.components.rigid_components;
  j["interdependent_sets"] = a.components.interdependent_sets;
  nlohmann::json suggested = nlohmann::json::array();
  for (const Edge& e : a.enforcement.added) suggested.push_back({e.tail, e.head});
  j["suggested_edges"] = suggested;
  // Extras (compatible extensions of the contract).
  j["rank_deficiency"] = a.rigidity.required_rank - a.rigidity.rank;
  j["connected_components"] = a.connected_components;
  j["scale_null_dimension"] = a.components.null_dimension;
  j["method"] = a.sparse ? "sparse" : "dense";
  j["rank_decided_by"] = a.rigidity.rank_decided_by;
  if (std::isfinite(a.rigidity.certificate_margin)) {
    j["certificate_margin"] = a.rigidity.certificate_margin;
  }
  if (!std::isnan(a.rigidity.rigidity_eigenvalue_upper_bound)) {
    j["rigidity_eigenvalue_upper_bound"] = a.rigidity.rigidity_eigenvalue_upper_bound;
    j["rigidity_eigenvalue_residual"] = a.rigidity.rigidity_eigenvalue_residual;
  }
  if (!a.note.empty()) j["note"] = a.note;
  return j;
}

std::string analysis_report(const FrameworkAnalysis& a, const Graph& graph) {
  std::ostringstream out;
  const RigidityReport& r = a.rigidity;
  out << r.agents << " agents, " << r.edges << " edges in " << r.dimension << "-D, "
      << a.connected_components << " connected component"
      << (a.connected_components == 1 ? "" : "s") << "\n";
  out << "rank R = " << r.rank << ", required dn - d - 1 = " << r.required_rank;
  if (r.infinitesimally_rigid) {
    out << ": infinitesimally bearing rigid (Zhao & Zelazo Thm 4)";
    if (r.rank_decided_by == "certificate") {
      out << ", certified by vertex additions and body merges (no factorisation)";
    } else if (r.rank_decided_by == "modular") {
      out << ", certified by its exact rank over F_p, p = 2^31 - 1 (no factorisation)";
    }
    out << "\n";
    if (std::isnan(r.rigidity_eigenvalue)) {
      out << "rigidity eigenvalue lambda_{d+2} (Thm 11): not resolved: "
          << r.rigidity_eigenvalue_unresolved << "\n";
      if (!std::isnan(r.rigidity_eigenvalue_upper_bound)) {
        out << "rigidity eigenvalue lambda_{d+2} <= " << r.rigidity_eigenvalue_upper_bound
            << " (Lanczos upper bound, residual " << r.rigidity_eigenvalue_residual << ")\n";
      }
    } else {
      out << "rigidity eigenvalue lambda_{d+2} = " << r.rigidity_eigenvalue << " (Thm 11)\n";
    }
  } else {
    out << ": NOT infinitesimally bearing rigid, rank deficiency "
        << r.required_rank - r.rank << " (Zhao & Zelazo Thm 4)\n";
  }
  out << "globally bearing rigid: " << (r.globally_rigid ? "yes" : "no") << " (Thm 2)\n";
  out << "scale null space of M: dimension " << a.components.null_dimension
      << " (Tron et al. (25); 1 means rigid)\n";
  const auto& comps = a.components.rigid_components;
  out << comps.size() << " maximal rigid component" << (comps.size() == 1 ? "" : "s")
      << " (Tron et al. Cor 11), as edge indices and agents:\n";
  const size_t shown = std::min<size_t>(comps.size(), 50);
  for (size_t c = 0; c < shown; ++c) {
    std::vector<int> agents;
    for (int k : comps[c]) {
      agents.push_back(graph.edge(k).tail);
      agents.push_back(graph.edge(k).head);
    }
    std::sort(agents.begin(), agents.end());
    agents.erase(std::unique(agents.begin(), agents.end()), agents.end());
    out << "  " << c << ": edges " << list(comps[c]) << "  agents " << list(agents) << "\n";
  }
  if (shown < comps.size()) out << "  ... " << comps.size() - shown << " more\n";
  const auto& sets = a.components.interdependent_sets;
  if (sets.size() != comps.size()) {
    out << sets.size() << " interdependent edge sets (Thm 10); sets that are not connected "
        << "split into several components\n";
  }
  if (!r.infinitesimally_rigid) {
    if (a.suggestions_computed && !a.enforcement.added.empty()) {
      out << "add " << a.enforcement.added.size() << " edge"
          << (a.enforcement.added.size() == 1 ? "" : "s")
          << " to make it infinitesimally rigid (Tron et al. Prop 13; lower bound "
          << a.enforcement.lower_bound << "):";
      for (const Edge& e : a.enforcement.added) out << " [" << e.tail << ", " << e.head << "]";
      out << "\n";
    }
    if (!a.note.empty()) out << a.note << "\n";
  }
  return out.str();
}

}  // namespace sextant
