#pragma once
// What the main() of every Sextant program shares (sextant, sextant-world, sextant-agent and
// agent programs built on the agent library): one mapping of failures to exit codes and one
// way to stop on SIGINT / SIGTERM.

#include <atomic>
#include <functional>

namespace CLI {
class App;
}

namespace sextant::app {

/// Exit codes of every program (docs/architecture.md, "Conventions"): 0 done, 1 the run itself failed, 2 bad input.
constexpr int kExitDone = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

/// Parses the command line into `cli` and runs `body`, turning what goes wrong into the exit
/// code and one line on stderr naming the program: a bad command line (CLI11 prints its own
/// message) and InputError exit 2, any other exception 1; --help and --version exit 0.
int run(CLI::App& cli, int argc, char** argv, const std::function<int()>& body);

/// Sets the returned flag on SIGINT and SIGTERM (installed once per process).
const std::atomic<bool>& stop_on_signals();

}  // namespace sextant::app
