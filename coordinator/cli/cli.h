#pragma once
// Sub-commands of the `sextant` CLI. Each lives in its own cmd_<name>.cpp, registers itself on
// the app, and reports its result through Context::exit_code (0 done, 1 run failed, 2 bad
// input). main() only wires them and turns exceptions into exit codes.

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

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
#ifdef SEXTANT_HAVE_VIEW
void add_view(CLI::App& app, Context& context);
#endif
#if defined(SEXTANT_HAVE_VIEW) && defined(SEXTANT_HAVE_DDS)
/// `sextant run --view [P]`: the view of the run being started, live on its domain, serving
/// until the returned handle is destroyed (cmd_view.cpp). `port` empty: 8765.
struct RunView;
struct RunViewOptions {
  std::string port;
  std::string scenario_file;
  std::string mode;  // lockstep | realtime
  int domain = 0;
  std::string out;
  std::string profile_file;
  std::string profile;
  std::string security_dir;  // the run's credentials: the view takes the monitor identity
  bool discovery_client = false;  // the run discovers through the world's server
  std::string discovery_address;
};
std::shared_ptr<RunView> start_run_view(const RunViewOptions& options);
#endif
/// Hidden `completion bash`: added last, it writes the completion of every command before it.
void add_completion(CLI::App& app, Context& context);
#ifdef SEXTANT_HAVE_DDS
void add_run(CLI::App& app, Context& context);
void add_monitor(CLI::App& app, Context& context);
void add_security(CLI::App& app, Context& context);
#endif

}  // namespace sextant::cli
