// Formation files (docs/scenarios.md): positions or bearings, the graph, their checks.
#include "sextant/formats/scenario_file.h"

#include "sextant/geometry/geometry.h"
#include "yaml_fields.h"

namespace sextant {

namespace yaml_fields {

Formation parse_formation(const YAML::Node& node, const std::string& file,
                          const std::string& prefix) {
  Fields f(node, file, prefix);
  Formation formation;
  formation.source = file;
  const int d = static_cast<int>(f.required_integer("dimension", 2, kMaxDimension));
  formation.dimension = d;

  const bool has_positions = f.has("positions");
  const bool has_bearings = f.has("bearings");
  if (has_positions == has_bearings) {
    f.fail(f.name("positions"), "give exactly one of positions or bearings");
  }

  const YAML::Node edge_list = f.require("edges");
  if (!edge_list.IsSequence() || edge_list.size() == 0) {
    f.fail(f.name("edges"), "must be a non-empty list of [i, j] pairs", edge_list);
  }
  std::vector<Edge> edges;
  int max_index = -1;
  for (size_t k = 0; k < edge_list.size(); ++k) {
    const std::string field = f.name("edges") + "[" + std::to_string(k) + "]";
    const YAML::Node e = edge_list[k];
    if (!e.IsSequence() || e.size() != 2) f.fail(field, "must be a pair [i, j]", e);
    const int i = static_cast<int>(f.integer_of(e[0], field + "[0]", 0, kMaxCount));
    const int j = static_cast<int>(f.integer_of(e[1], field + "[1]", 0, kMaxCount));
    edges.push_back({i, j});
    max_index = std::max({max_index, i, j});
  }

  int n;
  if (has_positions) {
    formation.positions = rows_of(f, f.get("positions"), f.name("positions"), d, kMaxCoordinate);
    n = static_cast<int>(formation.positions.cols());
    if (f.has("agents")) f.fail(f.name("agents"), "only with bearings (positions give the count)");
  } else {
    n = static_cast<int>(f.integer("agents", max_index + 1, 2, kMaxCount));
  }
  if (n < 2) f.fail(f.name("positions"), "a formation needs at least 2 agents");
  const std::string edge_problem = validate_edges(n, edges);
  if (!edge_problem.empty()) f.fail(f.name("edges"), edge_problem);
  formation.graph = Graph(n, std::move(edges));

  if (has_positions) {
    for (int k = 0; k < formation.graph.edge_count(); ++k) {
      const Edge& e = formation.graph.edge(k);
      if ((formation.positions.col(e.head) - formation.positions.col(e.tail)).norm() <=
          kCoincidentTolerance * std::max(1.0, formation.positions.norm())) {
        f.fail(f.name("edges") + "[" + std::to_string(k) + "]",
               "endpoints " + std::to_string(e.tail) + " and " + std::to_string(e.head) +
                   " coincide in positions");
      }
    }
    formation.bearings = bearings_of(formation.graph, formation.positions);
  } else {
    const YAML::Node list = f.get("bearings");
    const std::string field = f.name("bearings");
    formation.bearings = rows_of(f, list, field, d);
    if (formation.bearings.cols() != formation.graph.edge_count()) {
      f.fail(field, "needs one bearing per edge: " + std::to_string(formation.graph.edge_count()) +
                        " edges, " + std::to_string(formation.bearings.cols()) + " bearings");
    }
    for (int k = 0; k < formation.bearings.cols(); ++k) {
      const double norm = formation.bearings.col(k).norm();
      if (std::abs(norm - 1.0) > kUnitNormTolerance) {
        std::ostringstream what;
        what << "must be a unit vector (norm " << norm << ")";
        f.fail(field + "[" + std::to_string(k) + "]", what.str(), list[k]);
      }
      formation.bearings.col(k) /= norm;
    }
    formation.from_bearings = true;
    const TargetFormation target =
        target_formation(formation.graph, formation.bearings, Eigen::VectorXd::Zero(d), 1.0);
    if (target.null_dimension > d + 1) {
      f.fail(field, "the bearings do not fix the positions up to translation and scale "
                    "(the framework is not infinitesimally bearing rigid); give positions");
    }
    if (target.residual > kFeasibleResidual) {
      std::ostringstream what;
      what << "infeasible: no configuration has these bearings (residual " << target.residual
           << ")";
      f.fail(field, what.str());
    }
    formation.positions = target.positions;
  }
  f.finish();
  return formation;
}

}  // namespace yaml_fields

Formation load_formation(const std::string& path) {
  const YAML::Node root = yaml_fields::load_yaml(path);
  return yaml_fields::parse_formation(root, path, "");
}

Formation parse_formation_text(const std::string& text, const std::string& file) {
  return yaml_fields::parse_formation(yaml_fields::parse_yaml_text(text, file), file, "");
}

}  // namespace sextant
