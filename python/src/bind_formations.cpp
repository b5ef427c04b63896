// Formations and their rigidity: load_formation, a formation from arrays (validated as a
// file), analyze (the JSON of `sextant analyze --json`), the generators of `sextant generate`.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <random>
#include <string>

#include "module.h"
#include "sextant/base/error.h"
#include "sextant/formats/formation_text.h"
#include "sextant/formats/scenario_file.h"
#include "sextant/generate/frameworks.h"
#include "sextant/rigidity/framework_analysis.h"

namespace py = pybind11;

namespace sextant::python {

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using EdgeArray = Eigen::Matrix<long, Eigen::Dynamic, 2, Eigen::RowMajor>;

EdgeArray edge_array(const Graph& graph) {
  EdgeArray edges(graph.edge_count(), 2);
  for (int k = 0; k < graph.edge_count(); ++k) {
    edges(k, 0) = graph.edge(k).tail;
    edges(k, 1) = graph.edge(k).head;
  }
  return edges;
}

void require_range(const char* name, double value, double low, double high) {
  if (!(value >= low && value <= high)) {
    throw InputError(std::string(name) + ": " + std::to_string(value) + " is not in [" +
                     std::to_string(low) + ", " + std::to_string(high) + "]");
  }
}

Formation generated(Formation formation, const std::string& source) {
  formation.source = source;
  return formation;
}

}  // namespace

void bind_formations(py::module_& m) {
  py::class_<Formation>(m, "Formation",
                        "A target formation G(p*): the graph, the positions and the bearings")
      .def_readonly("dimension", &Formation::dimension)
      .def_property_readonly("agents", [](const Formation& f) { return f.graph.agents(); })
      .def_property_readonly(
          "positions", [](const Formation& f) { return RowMatrix(f.positions.transpose()); },
          "(n, d) array: p*_i in row i")
      .def_property_readonly("edges", [](const Formation& f) { return edge_array(f.graph); },
                             "(m, 2) array: edge k joins edges[k, 0] (tail) to edges[k, 1]")
      .def_property_readonly(
          "bearings", [](const Formation& f) { return RowMatrix(f.bearings.transpose()); },
          "(m, d) array: g*_k, the unit vector from tail to head of edge k")
      .def_readonly("from_bearings", &Formation::from_bearings)
      .def_readonly("source", &Formation::source)
      .def("text", &formation_text,
           "The formation file of this formation (what `sextant generate` writes)")
      .def("__repr__", [](const Formation& f) {
        return "<sextant.Formation " + f.source + ": " + std::to_string(f.graph.agents()) +
               " agents, " + std::to_string(f.graph.edge_count()) + " edges in " +
               std::to_string(f.dimension) + "-D>";
      });

  m.def("load_formation", &load_formation, py::arg("path"),
        py::call_guard<py::gil_scoped_release>(),
        "Reads a formation file (docs/scenarios.md), validated as `sextant analyze` does");
  m.def("parse_formation_text", &parse_formation_text, py::arg("text"), py::arg("name"),
        py::call_guard<py::gil_scoped_release>(),
        "A formation from the text of a formation file; `name` names it in messages");

  m.def(
      "analyze_json",
      [](const Formation& f, const std::string& method, bool suggest, double sv_threshold,
         double angle_tolerance) {
        AnalysisOptions options;
        ComponentOptions& c = options.enforcement.components;
        if (method == "dense") {
          c.method = ComponentOptions::Method::kDense;
        } else if (method == "sparse") {
          c.method = ComponentOptions::Method::kSparse;
        } else if (method != "auto") {
          throw InputError("method: " + method + " is not one of auto, dense, sparse");
        }
        if (sv_threshold != -1.0) require_range("sv_threshold", sv_threshold, 0.0, 1.0);
        c.singular_value_threshold = sv_threshold;
        c.angle_tolerance = angle_tolerance;
        options.suggest = suggest;
        std::string json;
        run_released([&] {
          json = analysis_json(analyze_framework(f.graph, f.positions, f.bearings, options)).dump();
        });
        return json;
      },
      py::arg("formation"), py::arg("method") = "auto", py::arg("suggest") = true,
      py::arg("sv_threshold") = -1.0, py::arg("angle_tolerance") = -1.0,
      "The JSON object `sextant analyze --json` prints for the formation (as a string)");

  m.def(
      "henneberg",
      [](int n, int d, std::uint64_t seed, double type_two) {
        require_range("n", n, 2, 10000000);
        require_range("type_two", type_two, 0.0, 1.0);
        std::mt19937_64 rng(seed);
        return generated(henneberg_framework(rng, d, n, type_two),
                         "henneberg(n=" + std::to_string(n) + ", d=" + std::to_string(d) +
                             ", seed=" + std::to_string(seed) + ")");
      },
      py::arg("n"), py::arg("d") = 3, py::arg("seed") = 1, py::arg("type_two") = 0.5,
      py::call_guard<py::gil_scoped_release>());
  m.def(
      "lattice",
      [](int n, int d, double spacing) {
        require_range("n", n, 2, 10000000);
        if (!(spacing > 0.0)) throw InputError("spacing: must be positive");
        return generated(lattice_framework(d, n, spacing),
                         "lattice(n=" + std::to_string(n) + ", d=" + std::to_string(d) + ")");
      },
      py::arg("n"), py::arg("d") = 3, py::arg("spacing") = 1.0,
      py::call_guard<py::gil_scoped_release>());
  m.def(
      "clusters",
      [](int n, int d, int clusters, std::uint64_t seed, double type_two) {
        require_range("n", n, 2, 10000000);
        require_range("clusters", clusters, 1, 1000000);
        require_range("type_two", type_two, 0.0, 1.0);
        std::mt19937_64 rng(seed);
        return generated(cluster_framework(rng, d, n, clusters, type_two),
                         "clusters(n=" + std::to_string(n) + ", d=" + std::to_string(d) +
                             ", clusters=" + std::to_string(clusters) +
                             ", seed=" + std::to_string(seed) + ")");
      },
      py::arg("n"), py::arg("d") = 3, py::arg("clusters") = 4, py::arg("seed") = 1,
      py::arg("type_two") = 0.5, py::call_guard<py::gil_scoped_release>());
}

}  // namespace sextant::python
