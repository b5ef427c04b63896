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

/// Exit codes of every program (DESIGN.md): 0 done, 1 the run itself failed, 2 bad input.
constexpr int kExitDone = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

/// Sextant's version (the CMake project's), as every program's --version prints it after its
/// name: "sextant-world 0.1.0".
const char* version();

/// Parses the command line into `cli` and runs `body`, turning what goes wrong into the exit
/// code and one line on stderr naming the program: a bad command line (CLI11 prints its own
/// message) and InputError exit 2, any other exception 1; --help and --version (added here
/// unless `cli` has its own) exit 0.
int run(CLI::App& cli, int argc, char** argv, const std::function<int()>& body);

/// Sets the returned flag on SIGINT and SIGTERM (installed once per process).
const std::atomic<bool>& stop_on_signals();

/// The process's work is done and its outputs are complete (a world's summary.json written, an
/// agent's run over); what is left is leaving the DDS domain. From now on a fatal signal (an
/// assertion inside the middleware while it leaves, docs/reliability.md) ends the process
/// with `exit_code`, the code the run earned, and one line on stderr that names the signal
/// ("ended by <signal> after its outputs were complete"), instead of by the signal. Not under
/// AddressSanitizer, whose own report is worth more.
void outputs_complete(int exit_code);

}  // namespace sextant::app
