#include "sextant/plan/run_plan.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <random>

#include "sextant/app/files.h"
#include "sextant/base/error.h"
#include "sextant/dds/convert.h"
#include "sextant/formats/scenario_file.h"
#include "sextant/model/faults.h"

namespace sextant::plan {

namespace {

/// A secure run discovers by SIMPLE whatever its size: Fast DDS 2.9.1's discovery server
/// carries no DDS-Security (it never authenticates its clients, and its announcements, RTPS-
/// protected, assert in SecurityManager::encode_rtps_message: docs/security.md, "Discovery").
bool use_discovery_server(const RunRequest& request, int agents) {
  if (request.secure) {
    if (request.discovery == "server") {
      throw InputError("--discovery server: a secure run discovers by simple (Fast DDS 2.9's "
                       "discovery server does not carry DDS-Security: docs/security.md); give "
                       "--discovery simple or auto");
    }
    return false;
  }
  return request.discovery == "server" ||
         (request.discovery == "auto" && agents > kDiscoveryServerAbove);
}

/// `--topics auto` (the default) gives every agent its own command, status and spec topic
/// when the run discovers through the world's server, and keeps the shared topics with SIMPLE.
/// The shared spec topic is keyed and transient local: every agent that matches the world's
/// spec writer is sent all n specs and keeps one (n^2 samples at start-up); per agent each spec
/// goes once to its reader, and the server passes an agent only its own topics' endpoints: 128
/// agents matched in 14.8 s instead of 26.0 s. Under SIMPLE discovery every participant is
/// told of all the world's endpoints, 4n of them per agent then instead of n + 3: 64 agents
/// took 17.7 s, against 6.0 s with the server (docs/runtime.md, "Topics"; docs/performance.md).
bool use_per_agent_topics(const RunRequest& request, int agents) {
  if (request.topics == "shared" && request.secure) {
    throw InputError("--topics shared: a secure run has a topic per agent (its permissions "
                     "name topics, not keys); give --topics per-agent or auto");
  }
  return request.topics == "per-agent" || request.secure ||
         (request.topics == "auto" && use_discovery_server(request, agents));
}

/// --rt-priority P > 0 (when permitted) wins; else --scheduling, where auto is batch in
/// lockstep (the world's fan-out of sensing writes is not preempted by the agents it wakes:
/// docs/performance.md) and normal in realtime (agents keep their wake-up latency).
launcher::Scheduling resolve_scheduling(const RunRequest& request, Mode mode) {
  launcher::Scheduling s;
  if (request.rt_priority > 0 && request.rt_permitted) {
    s.policy = launcher::Scheduling::Policy::kRoundRobin;
    s.priority = request.rt_priority;
  } else if (request.scheduling == "batch" ||
             (request.scheduling == "auto" && mode == Mode::kLockstep)) {
    s.policy = launcher::Scheduling::Policy::kBatch;
  }
  return s;
}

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

}  // namespace

/// What a run of `agents` processes needs on this kind of machine (2 cores): they start one
/// after the other, and until all are matched a busy process answers late. No participant is
/// ever dropped by a participant lease (the profiles' is infinite, docs/reliability.md); the
/// default start-up timeout is 60 s, or one second per agent above.
double default_start_timeout_s(int agents) { return std::max(60.0, 1.0 * agents); }

Scenario world_scenario(const std::string& path, const std::string& mode,
                        std::optional<int> domain) {
  Scenario scenario = load_scenario(path);
  if (!mode.empty()) scenario.runtime.mode = parse_mode(mode, "--mode");
  scenario.runtime.domain = dds::resolve_domain(domain, scenario.runtime.domain);
  return scenario;
}

RunPlan resolve(const RunRequest& request) {
  RunPlan plan;
  plan.scenario = load_scenario(request.scenario);
  Scenario& scenario = plan.scenario;
  if (request.mode) scenario.runtime.mode = *request.mode;
  plan.mode = scenario.runtime.mode;
  plan.scheduling = resolve_scheduling(request, plan.mode);
  if (request.kill_processes && plan.mode == Mode::kLockstep) {
    throw InputError("--kill-processes needs runtime.mode realtime (or --mode realtime): in "
                     "lockstep a kill acts in the world, so that the run equals `sim`");
  }
  if (!request.agent_program.empty()) {
    plan.agent_program = checked_agent_program(request.agent_program);
  }
  dds::require_fits_topics(scenario);
  check_faults_supported(scenario);  // rk4 with faults: exit 2 before anything starts
  const int agents = scenario.agents();
  plan.discovery_server = use_discovery_server(request, agents);
  plan.topics = use_per_agent_topics(request, agents) ? dds::TopicLayout::kPerAgent
                                                      : dds::TopicLayout::kShared;
  plan.start_timeout_s =
      request.start_timeout_s > 0.0 ? request.start_timeout_s : default_start_timeout_s(agents);
  plan.domain = dds::resolve_domain(request.domain, scenario.runtime.domain);
  scenario.runtime.domain = plan.domain;
  dds::require_ports_fit(plan.domain, dds::agent_participant_id(agents - 1));
  plan.profile_file =
      request.profile_file.empty() ? dds::default_profile_file() : request.profile_file;
  plan.run_id = new_run_id();
  return plan;
}

launcher::RunPlan processes(const RunPlan& plan, const RunRequest& request,
                            const std::string& security_dir) {
  const int agents = plan.scenario.agents();
  std::vector<std::string> common = {"--domain", std::to_string(plan.domain), "--run-id",
                                     std::to_string(plan.run_id)};
  // The profile file resolved here goes to every process: an agent program built elsewhere
  // (--agent-program) has no data directory beside it (docs/extending.md).
  common.insert(common.end(), {"--profile-file", plan.profile_file});
  if (!request.profile.empty()) common.insert(common.end(), {"--profile", request.profile});
  // Each process takes its own identity of the set from its role (world, agent-<i>).
  if (!security_dir.empty()) common.insert(common.end(), {"--secure", security_dir});
  if (plan.topics == dds::TopicLayout::kPerAgent) {
    common.insert(common.end(), {"--topics", "per-agent"});
  }

  launcher::RunPlan run;
  run.domain = plan.domain;
  run.shm.max_participant_id = dds::agent_participant_id(agents - 1);
  run.scheduling = plan.scheduling;
  run.kill_processes = request.kill_processes;
  run.quiet = request.quiet;
  run.logs = request.out + "/logs";
  std::filesystem::create_directories(run.logs);
  // The world is told the plan's mode (and, in `common`, its domain): it applies neither
  // again from the scenario or the environment.
  run.world = {request.world_program.empty() ? app::sibling_executable("sextant-world").string()
                                             : request.world_program,
               request.scenario, "--out",
               request.out, "--launch-time-ns", std::to_string(now_ns()), "--start-timeout",
               std::to_string(plan.start_timeout_s), "--mode", mode_name(plan.mode)};
  run.world.insert(run.world.end(), common.begin(), common.end());
  // Discovery only where there is traffic: the world announces itself to the run's ids
  // (world 0, agents 1..n), an agent to the world's alone, so agents never discover each
  // other (they share no topic: n^2 participant and endpoint exchanges saved at start-up).
  // Observers with automatic ids announce to all and are answered by everyone they reach.
  run.world.insert(run.world.end(),
                   {"--max-peer-id", std::to_string(dds::agent_participant_id(agents - 1))});
  // Or no SIMPLE discovery at all: the world is the run's discovery server, every agent its
  // client, and the server passes each agent only the world's endpoints that match its own.
  std::vector<std::string> address;
  if (!request.discovery_address.empty()) {
    address = {"--discovery-address", request.discovery_address};
  }
  if (plan.discovery_server) {
    run.shm.pool_prefixes.push_back(dds::discovery_server_prefix(plan.domain));
    run.world.insert(run.world.end(), {"--discovery", "server"});
    run.world.insert(run.world.end(), address.begin(), address.end());
  }
  if (request.quiet) run.world.push_back("--quiet");
  if (request.json) run.world.push_back("--json");
  if (request.record_commands) run.world.push_back("--record-commands");
  if (request.no_mcap) run.world.push_back("--no-mcap");
  const std::string agent_program = plan.agent_program.empty()
                                        ? app::sibling_executable("sextant-agent").string()
                                        : plan.agent_program;
  for (int i = 0; i < agents; ++i) {
    std::vector<std::string> args = {agent_program, "--agent", std::to_string(i)};
    args.insert(args.end(), common.begin(), common.end());
    args.insert(args.end(), {"--max-peer-id", std::to_string(dds::kWorldParticipantId)});
    if (plan.discovery_server) {
      args.insert(args.end(), {"--discovery", "client"});
      args.insert(args.end(), address.begin(), address.end());
    }
    run.agents.push_back(std::move(args));
  }
  return run;
}

}  // namespace sextant::plan
