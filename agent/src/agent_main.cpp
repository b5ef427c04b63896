#include "sextant/agent/agent_main.h"

#include <CLI/CLI.hpp>

#include "agent_node.h"
#include "sextant/app/main.h"
#include "sextant/dds/options.h"

namespace sextant::agent {

int agent_main(int argc, char** argv, const ControllerFactory& controllers,
               const ProgramOptions& program) {
  CLI::App cli{program.name + ": " + program.description, program.name};
  AgentOptions options;
  dds::ParticipantCli participant;
  cli.add_option("--agent", options.agent, "Agent id (0-based)")
      ->required()
      ->check(CLI::NonNegativeNumber);
  cli.add_option("--run-id", options.run, "Serve only this run (default: the first spec seen)");
  dds::add_participant_options(cli, participant, "0");
  if (program.add_options) program.add_options(cli);
  return app::run(cli, argc, argv, [&] {
    dds::apply_log_options(participant, "agent " + std::to_string(options.agent));
    const std::atomic<bool>& stop = app::stop_on_signals();
    options.participant = participant.participant;
    options.participant.domain = dds::resolve_domain(participant.domain, 0);
    options.controllers = controllers;
    options.sensing_filter = program.sensing_filter;
    AgentNode node(options);
    const int code = node.run(stop);
    app::outputs_complete(code);  // the run is over: what is left is leaving the domain
    return code;
  });
}

}  // namespace sextant::agent
