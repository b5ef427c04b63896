// The plan of a distributed run, as `sextant run` makes it (sextant/plan/run_plan.h): the
// scenario, the overrides and the environment resolved once, and the processes' command lines.
#include <pybind11/stl.h>

#include <string>

#include "module.h"
#include "sextant/plan/run_plan.h"

namespace py = pybind11;

namespace sextant::python {

void bind_plan(py::module_& m) {
  m.def(
      "plan_run",
      [](const std::string& scenario, const std::string& out, const std::string& mode,
         std::optional<int> domain, const std::string& agent_program, bool secure,
         const std::string& discovery, const std::string& topics, const std::string& scheduling,
         double start_timeout_s) {
        plan::RunRequest request;
        request.scenario = scenario;
        request.out = out;
        if (!mode.empty()) request.mode = parse_mode(mode, "mode");
        request.domain = domain;
        request.agent_program = agent_program;
        request.secure = secure;
        request.discovery = discovery;
        request.topics = topics;
        request.scheduling = scheduling;
        request.start_timeout_s = start_timeout_s;
        const plan::RunPlan plan = plan::resolve(request);
        py::dict d;
        d["mode"] = mode_name(plan.mode);
        d["domain"] = plan.domain;
        d["agents"] = plan.scenario.agents();
        d["discovery"] = plan.discovery_server ? "server" : "simple";
        d["topics"] = dds::topic_layout_name(plan.topics);
        d["start_timeout_s"] = plan.start_timeout_s;
        d["scheduling"] = launcher::scheduling_name(plan.scheduling);
        d["profile_file"] = plan.profile_file;
        d["agent_program"] = plan.agent_program.empty() ? "sextant-agent" : plan.agent_program;
        d["run_id"] = plan.run_id;
        return d;
      },
      py::arg("scenario"), py::arg("out") = "", py::arg("mode") = "",
      py::arg("domain") = py::none(), py::arg("agent_program") = "", py::arg("secure") = false,
      py::arg("discovery") = "auto", py::arg("topics") = "auto", py::arg("scheduling") = "auto",
      py::arg("start_timeout_s") = 0.0,
      "The plan `sextant run` makes for these options (a dict), checked as it checks them");
}

}  // namespace sextant::python
