#pragma once
// The whole of an agent program: `int main(int argc, char** argv) { return
// sextant::agent::agent_main(argc, argv, my_factory); }` gives a program with the command line
// and the DDS contract of sextant-agent (docs/extending.md), which `sextant run
// --agent-program PATH` starts once per agent. Neither this header nor controller.h includes a
// DDS header: a law program compiles against Sextant alone (the DDS node is internal).

#include <functional>
#include <string>

#include "sextant/agent/controller.h"

namespace CLI {
class App;
}

namespace sextant::agent {

/// What a program may add to the standard agent.
struct ProgramOptions {
  /// The program's name in --help and in log lines.
  std::string name = "sextant-agent";
  std::string description = "one bearing-only formation agent over DDS";
  /// Every sensing round is offered to it first; a round it refuses is ignored, as if lost
  /// in transport (a test program emulates a lossy link with it). Empty: every round counts.
  SensingFilter sensing_filter;
  /// Adds the program's own options (its law's parameters, say) to the command line; they
  /// are parsed before the factory is first called. `sextant run --agent-program` passes
  /// only the standard options, so each needs a default.
  std::function<void(CLI::App&)> add_options;
};

/// Parses the agent command line (--agent, --run-id, --domain, --profile-file, --profile,
/// --max-peer-id, --log-level), serves as that agent until the world leaves or SIGINT /
/// SIGTERM, and returns the exit code (0 done, 1 failed, 2 bad input).
int agent_main(int argc, char** argv, const ControllerFactory& controllers,
               const ProgramOptions& program = {});

}  // namespace sextant::agent
