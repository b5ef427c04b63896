// Laws written in Python as agent programs: sextant.agent.main(factory) is agent_main() of the
// C++ SDK (agent_main.h) with a ControllerFactory that calls the Python factory, and each
// Python controller is a Controller whose command() calls the Python one. Everything else (the
// command line, the DDS participant, validation, status, liveliness) is the agent library's.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "module.h"
#include "sextant/agent/agent_main.h"
#include "sextant/agent/controller.h"
#include "sextant/base/error.h"
#include "sextant/geometry/geometry.h"

namespace py = pybind11;

namespace sextant::python {

namespace {

/// What Python raised, with its traceback (the agent's log shows it in full).
std::string describe(const py::error_already_set& error) {
  try {
    const py::object lines = py::module_::import("traceback")
                                 .attr("format_exception")(error.type(), error.value(),
                                                           error.trace());
    return "the Python law raised:\n" + py::str("").attr("join")(lines).cast<std::string>();
  } catch (const std::exception&) {
    return std::string("the Python law raised ") + error.what();
  }
}

Eigen::VectorXd vector_of(const py::handle& x, const char* name) {
  try {
    return x.cast<Eigen::VectorXd>();
  } catch (const py::cast_error&) {
    throw InputError(std::string("command() returned a ") + name + " that is not a vector of "
                     "numbers: " + py::repr(x).cast<std::string>());
  }
}

/// The Python controller as a C++ one: command() takes the GIL on the middleware's thread.
class PythonController : public agent::Controller {
 public:
  explicit PythonController(py::object controller) : controller_(std::move(controller)) {}
  ~PythonController() override {
    py::gil_scoped_acquire gil;
    controller_ = py::object();
  }

  Twist command(const SensingRound& round) override {
    py::gil_scoped_acquire gil;
    // The middleware's receive thread keeps its Python thread state from round to round
    // (made once, not at every round).
    thread_local bool kept = false;
    if (!kept) {
      gil.inc_ref();
      kept = true;
    }
    try {
      const py::object answer = controller_.attr("command")(py::cast(round));
      Twist twist;
      if (py::isinstance<py::tuple>(answer) || py::isinstance<py::list>(answer)) {
        const py::sequence pair = answer;
        if (pair.size() != 2) {
          throw InputError("command() must return (v, w), got a sequence of " +
                           std::to_string(pair.size()));
        }
        twist.v = vector_of(pair[0], "v");
        if (!pair[1].is_none()) twist.w = vector_of(pair[1], "w");
      } else {
        throw InputError("command() must return (v, w), got " +
                         py::repr(answer).cast<std::string>());
      }
      return twist;  // its shape and finiteness are checked by the agent library
    } catch (py::error_already_set& error) {
      throw std::runtime_error(describe(error));
    }
  }

 private:
  py::object controller_;
};

}  // namespace

void bind_agent(py::module_& m) {
  // sextant.InputError (registered by module.cpp): a factory raising it refuses the spec.
  static PyObject* const input_error = m.attr("InputError").ptr();
  py::class_<Gains>(m, "Gains")
      .def_readonly("position", &Gains::position)
      .def_readonly("orientation", &Gains::orientation)
      .def("__repr__", [](const Gains& g) {
        return "Gains(position=" + std::to_string(g.position) +
               ", orientation=" + std::to_string(g.orientation) + ")";
      });
  py::class_<TargetBearing>(m, "TargetBearing")
      .def_readonly("neighbour", &TargetBearing::neighbour)
      .def_readonly("g_star", &TargetBearing::g_star, "g*_ij (size d, read-only)");
  py::class_<AgentSpec>(m, "AgentSpec", "What agent i is told of its run (spec in C++)")
      .def_readonly("agent", &AgentSpec::agent)
      .def_readonly("dimension", &AgentSpec::dimension)
      .def_property_readonly("law", [](const AgentSpec& s) { return law_name(s.law); })
      .def_readonly("gains", &AgentSpec::gains)
      .def_readonly("targets", &AgentSpec::targets);
  py::class_<NeighbourMeasurement>(m, "NeighbourMeasurement")
      .def_readonly("neighbour", &NeighbourMeasurement::neighbour)
      .def_readonly("g_B", &NeighbourMeasurement::g_B, "g_ij in the body frame B_i (size d)")
      .def_readonly("R_B_Bj", &NeighbourMeasurement::R_B_Bj,
                    "Q_i^T Q_j, the relative attitude (d x d)");
  py::class_<SensingRound>(m, "SensingRound", "What agent i senses in one round")
      .def_readonly("step", &SensingRound::step)
      .def_readonly("stage", &SensingRound::stage)
      .def_readonly("t", &SensingRound::t)
      .def_readonly("measurements", &SensingRound::measurements)
      .def_property_readonly(
          "neighbours",
          [](const SensingRound& r) {
            py::array_t<long> out(static_cast<py::ssize_t>(r.measurements.size()));
            auto o = out.mutable_unchecked<1>();
            for (size_t k = 0; k < r.measurements.size(); ++k) o(k) = r.measurements[k].neighbour;
            return out;
          },
          "(k,) array: the neighbours sensed this round, in the order of measurements")
      .def_property_readonly(
          "g_B",
          [](const SensingRound& r) {
            const py::ssize_t k = static_cast<py::ssize_t>(r.measurements.size());
            const py::ssize_t d = k ? r.measurements[0].g_B.size() : 0;
            py::array_t<double> out({k, d});
            auto o = out.mutable_unchecked<2>();
            for (py::ssize_t j = 0; j < k; ++j) {
              for (py::ssize_t a = 0; a < d; ++a) o(j, a) = r.measurements[j].g_B(a);
            }
            return out;
          },
          "(k, d) array: row j is measurements[j].g_B")
      .def_property_readonly(
          "R_B_Bj",
          [](const SensingRound& r) {
            const py::ssize_t k = static_cast<py::ssize_t>(r.measurements.size());
            const py::ssize_t d = k ? r.measurements[0].g_B.size() : 0;
            py::array_t<double> out({k, d, d});
            auto o = out.mutable_unchecked<3>();
            for (py::ssize_t j = 0; j < k; ++j) {
              for (py::ssize_t a = 0; a < d; ++a) {
                for (py::ssize_t b = 0; b < d; ++b) o(j, a, b) = r.measurements[j].R_B_Bj(a, b);
              }
            }
            return out;
          },
          "(k, d, d) array: [j] is measurements[j].R_B_Bj")
      .def_property_readonly(
          "R_W_B",
          [](const SensingRound& r) -> py::object {
            if (r.R_W_B.size() == 0) return py::none();
            return py::cast(r.R_W_B);
          },
          "The compass attitude R_W_B (global law only), else None");

  m.def("skew_coordinates",
        [](const Eigen::MatrixXd& W) {
          if (W.rows() != W.cols() || (W.rows() != 2 && W.rows() != 3)) {
            throw InputError("skew_coordinates: W must be 2 x 2 or 3 x 3, not " +
                             std::to_string(W.rows()) + " x " + std::to_string(W.cols()));
          }
          return Eigen::VectorXd(skew_coordinates(W));
        },
        py::arg("W"), "vee(W): the coordinates of a skew-symmetric matrix (3 in 3-D, 1 in 2-D)");
  m.def(
      "agent_main",
      [](std::vector<std::string> argv, py::object factory, const std::string& name,
         const std::string& description) {
        agent::ProgramOptions program;
        program.name = name;
        program.description = description;
        // The factory is copied by the agent library without the GIL: share one reference,
        // released with the GIL.
        const std::shared_ptr<py::object> held(new py::object(std::move(factory)),
                                               [](py::object* o) {
                                                 py::gil_scoped_acquire gil;
                                                 delete o;
                                               });
        const agent::ControllerFactory controllers =
            [held](const AgentSpec& spec) -> std::unique_ptr<agent::Controller> {
          py::gil_scoped_acquire gil;
          try {
            py::object controller = (*held)(spec);
            if (controller.is_none()) return nullptr;  // the agent library says so (exit 2)
            return std::make_unique<PythonController>(std::move(controller));
          } catch (py::error_already_set& error) {
            if (error.matches(input_error)) {
              // The law refuses the spec (as a C++ factory throwing InputError): exit 2.
              throw InputError(py::str(error.value()).cast<std::string>());
            }
            throw std::runtime_error(describe(error));
          }
        };
        std::vector<char*> args;
        for (std::string& a : argv) args.push_back(a.data());
        args.push_back(nullptr);
        int code = 0;
        {
          py::gil_scoped_release released;  // the middleware's threads take it for the law
          code = agent::agent_main(static_cast<int>(argv.size()), args.data(), controllers,
                                   program);
        }
        return code;
      },
      py::arg("argv"), py::arg("factory"), py::arg("name"), py::arg("description"),
      "agent_main() of the C++ SDK with a Python controller factory; returns the exit code");
}

}  // namespace sextant::python
