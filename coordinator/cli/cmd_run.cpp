// `sextant run SCENARIO --out DIR`: the distributed run. Starts sextant-world and one
// sextant-agent per agent (fork/exec, binaries next to this one), supervises them, and stops
// everything in order at the end, on error and on Ctrl-C: no orphan processes, no SHM files
// of the run left in /dev/shm. The outputs are those of `sim` (DESIGN.md contract).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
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
  launcher::Scheduling resolved;  // what the world and the agents are started with
  std::string agent_program;      // --agent-program: every agent's process (absolute path)
  CLI::Option* secure = nullptr;  // --secure [DIR]: given at all (count), and its DIR
  std::string security_dir;       // empty with --secure: the run makes its own set
  bool keep_credentials = false;
  std::string discovery = "auto";  // --discovery: auto, simple, server
  std::string discovery_address;   // --discovery-address: where the world's server listens
  std::string topics = "auto";     // --topics: auto, shared, per-agent
};

/// Above this many agents `run --discovery auto` (the default) discovers through the world's
/// discovery server instead of SIMPLE (docs/runtime.md, "Discovery"; docs/performance.md).
constexpr int kDiscoveryServerAbove = 32;

/// What a run of `agents` processes needs on this kind of machine (2 cores): they start one
/// after the other, and until all are matched a busy process answers late. No participant is
/// ever dropped by a participant lease (the profiles' is infinite, docs/reliability.md); the
/// default start-up timeout is 60 s, or one second per agent above.
double default_start_timeout_s(int agents) { return std::max(60.0, 1.0 * agents); }

/// A secure run discovers by SIMPLE whatever its size: Fast DDS 2.9.1's discovery server
/// carries no DDS-Security (it never authenticates its clients, and its announcements, RTPS-
/// protected, assert in SecurityManager::encode_rtps_message: docs/security.md, "Discovery").
bool use_discovery_server(const RunOptions& options, int agents) {
  if (options.secure->count() > 0) {
    if (options.discovery == "server") {
      throw InputError("--discovery server: a secure run discovers by simple (Fast DDS 2.9's "
                       "discovery server does not carry DDS-Security: docs/security.md); give "
                       "--discovery simple or auto");
    }
    return false;
  }
  return options.discovery == "server" ||
         (options.discovery == "auto" && agents > kDiscoveryServerAbove);
}

/// `run --topics auto` (the default) gives every agent its own command, status and spec topic
/// when the run discovers through the world's server, and keeps the shared topics with SIMPLE.
/// The shared spec topic is keyed and transient local: every agent that matches the world's
/// spec writer is sent all n specs and keeps one (n^2 samples at start-up); per agent each spec
/// goes once to its reader, and the server passes an agent only its own topics' endpoints: 128
/// agents matched in 14.8 s instead of 26.0 s. Under SIMPLE discovery every participant is
/// told of all the world's endpoints, 4n of them per agent then instead of n + 3: 64 agents
/// took 17.7 s, against 6.0 s with the server (docs/runtime.md, "Topics"; docs/performance.md).
bool use_per_agent_topics(const RunOptions& options, int agents) {
  if (options.topics == "shared" && options.secure->count() > 0) {
    throw InputError("--topics shared: a secure run has a topic per agent (its permissions "
                     "name topics, not keys); give --topics per-agent or auto");
  }
  return options.topics == "per-agent" || options.secure->count() > 0 ||
         (options.topics == "auto" && use_discovery_server(options, agents));
}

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

/// The absolute path of an executable agent program; InputError naming it otherwise.
std::string checked_agent_program(const std::string& path) {
  std::error_code error;
  const std::filesystem::path absolute = std::filesystem::absolute(path, error);
  if (error || !std::filesystem::is_regular_file(absolute) ||
      ::access(absolute.c_str(), X_OK) != 0) {
    throw InputError("--agent-program " + path + ": not an executable file");
  }
  return absolute.string();
}

/// --rt-priority P > 0 (when permitted) wins; else --scheduling, where auto is batch in
/// lockstep (the world's fan-out of sensing writes is not preempted by the agents it wakes:
/// docs/performance.md) and normal in realtime (agents keep their wake-up latency).
launcher::Scheduling resolve_scheduling(const RunOptions& options, Mode mode) {
  launcher::Scheduling s;
  if (options.rt_priority > 0) {
    s.policy = launcher::Scheduling::Policy::kRoundRobin;
    s.priority = options.rt_priority;
  } else if (options.scheduling == "batch" ||
             (options.scheduling == "auto" && mode == Mode::kLockstep)) {
    s.policy = launcher::Scheduling::Policy::kBatch;
  }
  return s;
}

std::uint64_t new_run_id() {
  std::random_device device;
  const std::uint64_t id = (static_cast<std::uint64_t>(device()) << 32) ^ device();
  return id == 0 ? 1 : id;
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// The processes of one run: the world and one agent each, on `domain`, outputs into `out`.
launcher::RunPlan plan_run(const RunOptions& options, const Scenario& scenario, int domain,
                           const std::string& out, const std::string& security_dir) {
  const std::uint64_t run = new_run_id();
  std::vector<std::string> common = {"--domain", std::to_string(domain), "--run-id",
                                     std::to_string(run)};
  // The profile file resolved here goes to every process: an agent program built elsewhere
  // (--agent-program) has no data directory beside it (docs/extending.md).
  common.insert(common.end(),
                {"--profile-file", options.profile_file.empty() ? dds::default_profile_file()
                                                                : options.profile_file});
  if (!options.profile.empty()) common.insert(common.end(), {"--profile", options.profile});
  // Each process takes its own identity of the set from its role (world, agent-<i>).
  if (!security_dir.empty()) common.insert(common.end(), {"--secure", security_dir});
  if (use_per_agent_topics(options, scenario.agents())) {
    common.insert(common.end(), {"--topics", "per-agent"});
  }

  launcher::RunPlan plan;
  plan.domain = domain;
  plan.shm.max_participant_id = dds::agent_participant_id(scenario.agents() - 1);
  plan.scheduling = options.resolved;
  plan.kill_processes = options.kill_processes;
  plan.quiet = options.quiet;
  plan.logs = out + "/logs";
  std::filesystem::create_directories(plan.logs);
  plan.world = {app::sibling_executable("sextant-world").string(), options.scenario, "--out", out,
                "--launch-time-ns", std::to_string(now_ns()), "--start-timeout",
                std::to_string(options.start_timeout_s > 0.0
                                   ? options.start_timeout_s
                                   : default_start_timeout_s(scenario.agents()))};
  plan.world.insert(plan.world.end(), common.begin(), common.end());
  // Discovery only where there is traffic: the world announces itself to the run's ids
  // (world 0, agents 1..n), an agent to the world's alone, so agents never discover each
  // other (they share no topic: n^2 participant and endpoint exchanges saved at start-up).
  // Observers with automatic ids announce to all and are answered by everyone they reach.
  plan.world.insert(plan.world.end(),
                    {"--max-peer-id", std::to_string(dds::agent_participant_id(scenario.agents() - 1))});
  // Or no SIMPLE discovery at all: the world is the run's discovery server, every agent its
  // client, and the server passes each agent only the world's endpoints that match its own.
  const bool server = use_discovery_server(options, scenario.agents());
  std::vector<std::string> address;
  if (!options.discovery_address.empty()) address = {"--discovery-address", options.discovery_address};
  if (server) {
    plan.shm.pool_prefixes.push_back(dds::discovery_server_prefix(domain));
    plan.world.insert(plan.world.end(), {"--discovery", "server"});
    plan.world.insert(plan.world.end(), address.begin(), address.end());
  }
  if (!options.mode.empty()) plan.world.insert(plan.world.end(), {"--mode", options.mode});
  if (options.quiet) plan.world.push_back("--quiet");
  if (options.json) plan.world.push_back("--json");
  if (options.record_commands) plan.world.push_back("--record-commands");
  const std::string agent_binary = options.agent_program.empty()
                                       ? app::sibling_executable("sextant-agent").string()
                                       : options.agent_program;
  for (int i = 0; i < scenario.agents(); ++i) {
    std::vector<std::string> args = {agent_binary, "--agent", std::to_string(i)};
    args.insert(args.end(), common.begin(), common.end());
    args.insert(args.end(), {"--max-peer-id", std::to_string(dds::kWorldParticipantId)});
    if (server) {
      args.insert(args.end(), {"--discovery", "client"});
      args.insert(args.end(), address.begin(), address.end());
    }
    plan.agents.push_back(std::move(args));
  }
  return plan;
}

}  // namespace

void add_run(CLI::App& app, Context& context) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* run = app.add_subcommand(
      "run", "Run a scenario distributed over DDS: the world and one process per agent "
             "(loopback by default); writes the same outputs as `sim` into --out");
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
                  "auto (default: simple up to " + std::to_string(kDiscoveryServerAbove) +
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
  run->add_flag("--keep-credentials", options->keep_credentials,
                "Keep the credentials `run --secure` made (it prints where)");
  run->callback([options, &context] {
    Scenario scenario = load_scenario(options->scenario);
    if (options->rt_priority > 0 && !launcher::can_use_realtime_priority(options->rt_priority)) {
      spdlog::warn("--rt-priority {}: SCHED_RR is not permitted here (needs root, "
                   "CAP_SYS_NICE or RLIMIT_RTPRIO); running with --scheduling {}",
                   options->rt_priority, options->scheduling);
      options->rt_priority = 0;
    }
    if (!options->mode.empty()) {  // as sextant-world applies --mode
      scenario.runtime.mode = parse_mode(options->mode, "--mode");
    }
    options->resolved = resolve_scheduling(*options, scenario.runtime.mode);
    if (options->kill_processes && scenario.runtime.mode == Mode::kLockstep) {
      throw InputError("--kill-processes needs runtime.mode realtime (or --mode realtime): in "
                       "lockstep a kill acts in the world, so that the run equals `sim`");
    }
    if (!options->agent_program.empty()) {
      options->agent_program = checked_agent_program(options->agent_program);
    }
    require_rigid_target(scenario.formation, options->allow_flexible);
    warn_unless_assumption_2(scenario);
    dds::require_fits_topics(scenario);
    check_faults_supported(scenario);  // rk4 with faults: exit 2 before anything starts
    use_per_agent_topics(*options, scenario.agents());  // --topics shared --secure: exit 2
    use_discovery_server(*options, scenario.agents());  // --discovery server --secure: exit 2
    const int domain = dds::resolve_domain(options->domain, scenario.runtime.domain);
    dds::require_ports_fit(domain, dds::agent_participant_id(scenario.agents() - 1));
    const std::string out =
        options->out.empty() ? default_out_dir(options->scenario, "run") : options->out;
    std::filesystem::create_directories(out);
    // A stale summary must not pass for this run's.
    std::filesystem::remove(out + "/summary.json");
    if (options->keep_credentials && options->secure->count() == 0) {
      throw InputError("--keep-credentials needs --secure");
    }
    std::optional<RunCredentials> credentials;
    if (options->secure->count() > 0) credentials.emplace(*options, scenario.agents(), out);
    context.exit_code = launcher::supervise(
        plan_run(*options, scenario, domain, out, credentials ? credentials->dir() : ""));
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
