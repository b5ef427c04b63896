#pragma once
// Sub-commands of the `sextant` CLI. Each lives in its own cmd_<name>.cpp, registers itself on
// the app, and reports its result through Context::exit_code (0 done, 1 run failed, 2 bad
// input). main() only wires them and turns exceptions into exit codes.

#include <CLI/CLI.hpp>

namespace sextant::cli {

struct Context {
  int exit_code = 0;
};

void add_sim(CLI::App& app, Context& context);
void add_analyze(CLI::App& app, Context& context);
void add_bench(CLI::App& app, Context& context);
void add_plot(CLI::App& app, Context& context);
void add_campaign(CLI::App& app, Context& context);
void add_generate(CLI::App& app, Context& context);
/// Hidden `completion bash`: added last, it writes the completion of every command before it.
void add_completion(CLI::App& app, Context& context);
#ifdef SEXTANT_HAVE_DDS
void add_run(CLI::App& app, Context& context);
void add_monitor(CLI::App& app, Context& context);
void add_security(CLI::App& app, Context& context);
#endif

}  // namespace sextant::cli
