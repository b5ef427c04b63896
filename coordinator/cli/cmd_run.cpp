// `sextant run SCENARIO --out DIR`: the distributed run. Starts sextant-world and one
// sextant-agent per agent (fork/exec, binaries next to this one), supervises them, and stops
// everything in order at the end, on error and on Ctrl-C: no orphan processes, no SHM files
// of the run left in /dev/shm. The outputs are those of `sim` (docs/scenarios.md, "Outputs").
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli.h"
#include "sextant/app/files.h"
#include "sextant/launcher/process_group.h"
#include "sextant/launcher/run_supervisor.h"
#include "rigidity_gate.h"
#include "run_options.h"
#include "run_output.h"
#include "sextant/base/error.h"
#include "sextant/model/faults.h"
#include "sextant/formats/scenario_file.h"
#include "sextant/dds/convert.h"
#include "sextant/dds/participant.h"
#include "sextant/dds/security.h"
#include "sextant/plan/run_plan.h"

namespace sextant::cli {

namespace {

// allow_flexible, no_plot, quiet, json, format; domain, scheduling, rt_priority: run_options.h
struct RunOptions : RunOutputOptions, ProcessOptions {
  std::string scenario;
  std::string out;
  std::string mode;
  std::string profile_file;
  std::string profile;
  double start_timeout_s = 0.0;  // 0: default_start_timeout_s(agents)
  bool record_commands = false;
  bool kill_processes = false;  // scripted kills end the agent's process (realtime only)
  std::string agent_program;      // --agent-program: every agent's process
  CLI::Option* secure = nullptr;  // --secure [DIR]: given at all (count), and its DIR
  std::string security_dir;       // empty with --secure: the run makes its own set
  bool keep_credentials = false;
  std::string discovery = "auto";  // --discovery: auto, simple, server
  std::string discovery_address;   // --discovery-address: where the world's server listens
  std::string topics = "auto";     // --topics: auto, shared, per-agent
  CLI::Option* view = nullptr;     // --view [P]: watch the run live (cmd_view.cpp)
  std::string view_port;
};

/// The credentials of a secure run: a set given by --secure DIR (checked for every process's
/// identity before anything starts), or one made for this run alone in a private directory
/// under --out, whose private keys go when the run ends unless --keep-credentials.
class RunCredentials {
 public:
  RunCredentials(const RunOptions& options, int agents, const std::string& out) {
    namespace security = dds::security;
    if (!options.security_dir.empty()) {
      dir_ = std::filesystem::absolute(options.security_dir).lexically_normal().string();
      security::check_credentials(dir_, security::kWorldIdentity);
      for (int i = 0; i < agents; ++i) {
        security::check_credentials(dir_, security::agent_identity(i));
      }
      return;
    }
    std::string pattern =
        std::filesystem::absolute(out).lexically_normal().string() + "/credentials.XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) {  // mode 0700
      throw InputError("--secure: cannot make a private directory " + pattern + " under --out");
    }
    dir_ = pattern;
    made_ = true;
    keep_ = options.keep_credentials;
    try {
      security::create_credentials(dir_, agents);
    } catch (...) {
      std::filesystem::remove_all(dir_);
      throw;
    }
  }
  ~RunCredentials() {
    if (!made_) return;
    std::error_code error;
    if (keep_) {
      std::cerr << "sextant: the run's credentials are kept in " << dir_ << std::endl;
    } else {
      dds::security::remove_private_keys(dir_);
      std::filesystem::remove_all(dir_, error);
    }
  }
  RunCredentials(const RunCredentials&) = delete;
  RunCredentials& operator=(const RunCredentials&) = delete;
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  bool made_ = false;
  bool keep_ = false;
};

}  // namespace

void add_run(CLI::App& app, Context& context) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* run = app.add_subcommand(
      "run", "Run a scenario distributed over DDS: the world and one process per agent "
             "(loopback by default); writes the same outputs as `sim` into --out, run.mcap with "
             "the DDS exchange too");
  run->add_option("scenario", options->scenario, "Scenario file (YAML)")->required();
  run->add_option("--out", options->out, "Output directory (default out/<scenario>-run)");
  add_domain_option(*run, *options, Command::kRun);
  run->add_option("--mode", options->mode, "Override runtime.mode")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  run->add_option("--profile-file", options->profile_file,
                  "Fast DDS XML profile file (default deploy/profiles/loopback.xml)");
  run->add_option("--profile", options->profile, "Participant profile name in that file");
  run->add_option("--start-timeout", options->start_timeout_s,
                  "Seconds to wait until every agent matched (default 60, or 1 per agent "
                  "above 60 agents)")
      ->check(CLI::PositiveNumber);
  add_run_output_options(*run, *options, Command::kRun);
  run->add_flag("--record-commands", options->record_commands,
                "Also write every applied body-frame command to DIR/commands.csv");
  run->add_option("--agent-program", options->agent_program,
                  "Run PATH as every agent's process instead of sextant-agent: a program on the "
                  "agent library (docs/extending.md) with sextant-agent's command line");
  run->add_flag("--kill-processes", options->kill_processes,
                "Carry out the scenario's kill faults on the agents' processes (SIGKILL at the "
                "kill, a new process at the restart) instead of in the world; realtime only");
  add_scheduling_options(*run, *options, Command::kRun);
  run->add_option("--discovery", options->discovery,
                  "auto (default: simple up to " + std::to_string(plan::kDiscoveryServerAbove) +
                      " agents, server above; always simple with --secure), simple, or "
                      "server: the world is the run's discovery server and the agents its "
                      "clients (docs/runtime.md)")
      ->check(CLI::IsMember({"auto", "simple", "server"}));
  run->add_option("--topics", options->topics,
                  "auto (default: per-agent with the discovery server and in secure runs, "
                  "shared otherwise), shared (one command, status and spec topic, keyed by "
                  "agent), or per-agent (docs/runtime.md)")
      ->check(CLI::IsMember({"auto", "shared", "per-agent"}));
  run->add_option("--discovery-address", options->discovery_address,
                  "ADDRESS[:PORT] of the world's discovery server (default 127.0.0.1 at the "
                  "world's metatraffic port)");
  options->secure =
      run->add_option("--secure", options->security_dir,
                      "DDS-Security (docs/security.md): with no DIR the run makes its own "
                      "credentials under --out and removes them at the end; with DIR it uses "
                      "the set of `sextant security init DIR`")
          ->expected(0, 1);
#ifdef SEXTANT_HAVE_VIEW
  options->view = run->add_option("--view", options->view_port,
                                  "Watch the run live in a web page and in Foxglove on port P "
                                  "(default 8765) of 127.0.0.1 (docs/view.md)")
                      ->expected(0, 1);
#endif
  run->add_flag("--keep-credentials", options->keep_credentials,
                "Keep the credentials `run --secure` made (it prints where)");
  run->callback([options, &context] {
    plan::RunRequest request;
    request.scenario = options->scenario;
    request.out = options->out.empty() ? default_out_dir(options->scenario, "run") : options->out;
    if (!options->mode.empty()) request.mode = parse_mode(options->mode, "--mode");
    request.domain = options->domain;
    request.profile_file = options->profile_file;
    request.profile = options->profile;
    request.start_timeout_s = options->start_timeout_s;
    request.record_commands = options->record_commands;
    request.no_mcap = options->no_mcap;
    request.kill_processes = options->kill_processes;
    request.quiet = options->quiet;
    request.json = options->json;
    request.scheduling = options->scheduling;
    request.rt_priority = options->rt_priority;
    request.agent_program = options->agent_program;
    request.secure = options->secure->count() > 0;
    request.discovery = options->discovery;
    request.discovery_address = options->discovery_address;
    request.topics = options->topics;
    if (options->rt_priority > 0 && !launcher::can_use_realtime_priority(options->rt_priority)) {
      spdlog::warn("--rt-priority {}: SCHED_RR is not permitted here (needs root, "
                   "CAP_SYS_NICE or RLIMIT_RTPRIO); running with --scheduling {}",
                   options->rt_priority, options->scheduling);
      request.rt_permitted = false;
    }
    const plan::RunPlan planned = plan::resolve(request);  // every check of the request
    require_rigid_target(planned.scenario.formation, options->allow_flexible);
    warn_unless_assumption_2(planned.scenario);
    const std::string& out = request.out;
    prepare_out_dir(out);  // exit 2 before any process starts
    // A stale summary must not pass for this run's.
    std::filesystem::remove(out + "/summary.json");
    if (options->keep_credentials && !request.secure) {
      throw InputError("--keep-credentials needs --secure");
    }
    std::optional<RunCredentials> credentials;
    if (request.secure) credentials.emplace(*options, planned.scenario.agents(), out);
#ifdef SEXTANT_HAVE_VIEW
    std::shared_ptr<RunView> view;
    if (options->view && options->view->count() > 0) {
      view = start_run_view({options->view_port, options->scenario, mode_name(planned.mode),
                             planned.domain, out, planned.profile_file, options->profile,
                             credentials ? credentials->dir() : "", planned.discovery_server,
                             options->discovery_address});
    }
#endif
    context.exit_code = launcher::supervise(
        plan::processes(planned, request, credentials ? credentials->dir() : ""));
#ifdef SEXTANT_HAVE_VIEW
    view.reset();  // the run ended: `sextant view OUT` replays it
#endif
    if (!std::filesystem::exists(out + "/summary.json")) {
      std::cerr << "sextant: run failed: the world wrote no summary (see above)" << std::endl;
      context.exit_code = context.exit_code == 0 ? 1 : context.exit_code;
      return;
    }
    if (!options->no_plot) draw_run(out, options->scenario, options->format);
    std::ifstream in(out + "/summary.json");
    const nlohmann::json summary = nlohmann::json::parse(in);
    std::cout << final_line(summary, out) << std::endl;
  });
}

}  // namespace sextant::cli
