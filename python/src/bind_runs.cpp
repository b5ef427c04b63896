// Scenarios and runs: load_scenario (a file, or the text of one: validated exactly as the CLI
// validates files), the reference simulation of `sextant sim` recorded into a run directory,
// and the run directory's tables read back to the same doubles (read_run).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <charconv>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "module.h"
#include "sextant/base/error.h"
#include "sextant/formats/scenario_file.h"
#include "sextant/model/assumptions.h"
#include "sextant/model/faults.h"
#include "sextant/model/simulator.h"

namespace py = pybind11;

namespace sextant::python {

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::string read_text(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw InputError(path + ": cannot read the file");
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

/// The numbers of one CSV line, each read back to the double %.17g wrote (std::from_chars).
void parse_row(const char* begin, const char* end, std::vector<double>& row,
               const std::string& where) {
  row.clear();
  const char* p = begin;
  while (p <= end) {
    const char* comma = p;
    while (comma < end && *comma != ',') ++comma;
    double x = 0.0;
    const auto [next, error] = std::from_chars(p, comma, x);
    if (error != std::errc() || next != comma) {
      throw InputError(where + ": not a number: '" + std::string(p, comma) + "'");
    }
    row.push_back(x);
    p = comma + 1;
  }
}

/// A run directory's CSV table: the header, then rows of `columns` numbers. Returns the rows
/// flattened; throws InputError naming the file and line otherwise.
std::vector<double> read_table(const std::string& path, const std::string& header,
                               size_t columns) {
  const std::string text = read_text(path);
  std::vector<double> values;
  std::vector<double> row;
  size_t line = 1;
  const char* p = text.data();
  const char* end = text.data() + text.size();
  const char* eol = std::find(p, end, '\n');
  if (std::string(p, eol) != header) {
    throw InputError(path + ":1: the header is not '" + header + "'");
  }
  p = eol == end ? end : eol + 1;
  values.reserve(text.size() / 8);
  while (p < end) {
    ++line;
    eol = std::find(p, end, '\n');
    const std::string where = path + ":" + std::to_string(line);
    parse_row(p, eol, row, where);
    if (row.size() != columns) {
      throw InputError(where + ": " + std::to_string(row.size()) + " numbers, expected " +
                       std::to_string(columns));
    }
    values.insert(values.end(), row.begin(), row.end());
    p = eol == end ? end : eol + 1;
  }
  return values;
}

/// trajectory.csv (t, agent, px, py, pz, qw, qx, qy, qz): a block of n rows (agents 0..n-1) per
/// recorded time. Returns (t (T,), positions (T, n, 3), attitudes (T, n, 4)).
py::tuple read_trajectory(const std::string& path) {
  std::vector<double> v;
  {
    py::gil_scoped_release released;
    v = read_table(path, "t,agent,px,py,pz,qw,qx,qy,qz", 9);
  }
  const size_t rows = v.size() / 9;
  size_t n = 0;
  while (n < rows && v[n * 9 + 1] == static_cast<double>(n)) ++n;
  if (rows == 0 || n == 0 || rows % n != 0) {
    throw InputError(path + ": expected blocks of rows for agents 0..n-1 at each time");
  }
  const size_t T = rows / n;
  py::array_t<double> t(static_cast<py::ssize_t>(T));
  py::array_t<double> positions({static_cast<py::ssize_t>(T), static_cast<py::ssize_t>(n),
                                 static_cast<py::ssize_t>(3)});
  py::array_t<double> attitudes({static_cast<py::ssize_t>(T), static_cast<py::ssize_t>(n),
                                 static_cast<py::ssize_t>(4)});
  auto tt = t.mutable_unchecked<1>();
  auto pp = positions.mutable_unchecked<3>();
  auto qq = attitudes.mutable_unchecked<3>();
  for (size_t k = 0; k < T; ++k) {
    tt(k) = v[k * n * 9];
    for (size_t i = 0; i < n; ++i) {
      const double* row = &v[(k * n + i) * 9];
      if (row[0] != tt(k) || row[1] != static_cast<double>(i)) {
        throw InputError(path + ":" + std::to_string(k * n + i + 2) + ": expected agent " +
                         std::to_string(i) + " at t = " + std::to_string(tt(k)));
      }
      for (int c = 0; c < 3; ++c) pp(k, i, c) = row[2 + c];
      for (int c = 0; c < 4; ++c) qq(k, i, c) = row[5 + c];
    }
  }
  return py::make_tuple(t, positions, attitudes);
}

/// errors.csv (t, bearing_error, sync_error) as a (T, 3) array.
RowMatrix read_errors(const std::string& path) {
  const std::vector<double> v = read_table(path, "t,bearing_error,sync_error", 3);
  return Eigen::Map<const RowMatrix>(v.data(), static_cast<Eigen::Index>(v.size() / 3), 3);
}

}  // namespace

void bind_runs(py::module_& m) {
  py::class_<Scenario>(m, "Scenario", "A validated scenario: a formation and how it is run")
      .def_readonly("name", &Scenario::name)
      .def_readonly("path", &Scenario::path)
      .def_readonly("formation", &Scenario::formation)
      .def_property_readonly("agents", &Scenario::agents)
      .def_property_readonly("dimension", &Scenario::dimension)
      .def_property_readonly("law", [](const Scenario& s) { return law_name(s.law); })
      .def_property_readonly("gains", [](const Scenario& s) {
        return py::make_tuple(s.gains.position, s.gains.orientation);
      })
      .def_readonly("dt", &Scenario::dt)
      .def_readonly("duration", &Scenario::duration)
      .def_property_readonly("steps", &Scenario::steps)
      .def_readonly("record_every", &Scenario::record_every)
      .def_property_readonly("integrator",
                             [](const Scenario& s) { return integrator_name(s.integrator); })
      .def_readonly("convergence_tolerance", &Scenario::convergence_tolerance)
      .def_property_readonly("mode", [](const Scenario& s) { return mode_name(s.runtime.mode); })
      .def_property_readonly("domain", [](const Scenario& s) { return s.runtime.domain; })
      .def_property_readonly("rate_hz", [](const Scenario& s) { return s.runtime.rate_hz; })
      .def_property_readonly("faults", [](const Scenario& s) { return s.faults.size(); })
      .def_property_readonly(
          "initial_positions",
          [](const Scenario& s) { return RowMatrix(s.initial_positions.transpose()); },
          "(n, d) array: p_i(0) in row i")
      .def_property_readonly(
          "initial_attitudes",
          [](const Scenario& s) {
            const int d = s.dimension();
            py::array_t<double> out({static_cast<py::ssize_t>(s.agents()),
                                     static_cast<py::ssize_t>(d), static_cast<py::ssize_t>(d)});
            auto o = out.mutable_unchecked<3>();
            for (int i = 0; i < s.agents(); ++i) {
              for (int r = 0; r < d; ++r) {
                for (int c = 0; c < d; ++c) o(i, r, c) = s.initial_orientations[i](r, c);
              }
            }
            return out;
          },
          "(n, d, d) array: R_W_Bi(0), agent i's attitude")
      .def("__repr__", [](const Scenario& s) {
        return "<sextant.Scenario " + s.name + ": " + std::to_string(s.agents()) + " agents in " +
               std::to_string(s.dimension()) + "-D, law " + law_name(s.law) + ", " +
               std::to_string(s.steps()) + " steps of " + std::to_string(s.dt) + " s>";
      });

  m.def("load_scenario", &load_scenario, py::arg("path"),
        py::call_guard<py::gil_scoped_release>(),
        "Reads a scenario file (docs/scenarios.md), validated as `sextant sim` does");
  m.def("parse_scenario_text", &parse_scenario_text, py::arg("text"), py::arg("name"),
        py::call_guard<py::gil_scoped_release>(),
        "A scenario from the text of a scenario file; `name` names it in messages and "
        "anchors a relative formation path");

  m.def(
      "simulate_into",
      [](const Scenario& scenario, const std::string& out) {
        check_faults_supported(scenario);
        SignalWatch watch;
        RecordedSimulation recorded;
        {
          py::gil_scoped_release released;
          recorded = record_simulation(scenario, out, [&](long, double, const WorldState&) {
            return !watch.interrupted();
          });
        }
        watch.rethrow();  // Ctrl-C: KeyboardInterrupt, the run recorded up to there
        return recorded.summary.dump();
      },
      py::arg("scenario"), py::arg("out"),
      "Runs `sextant sim`'s reference simulation into the directory `out`; returns "
      "summary.json's text");
  m.def("assumption_2", [](const Scenario& scenario) {
    return assumption_2_json(check_assumption_2(scenario)).dump();
  });
  m.def("read_trajectory", &read_trajectory, py::arg("path"));
  m.def("read_errors", &read_errors, py::arg("path"), py::call_guard<py::gil_scoped_release>());
}

}  // namespace sextant::python
