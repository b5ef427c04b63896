#pragma once
// A distributed run planned once (docs/runtime.md): what the command line asks (RunRequest),
// with the scenario and the environment, resolved and checked into a RunPlan, from which the
// processes' command lines follow (launcher::RunPlan). `sextant run` and `campaign
// --distributed` plan through here, the world takes the plan's mode and domain as given
// (world_scenario), and Python reads plans through the module (sextant.plan_run).

#include <cstdint>
#include <optional>
#include <string>

#include "sextant/dds/participant.h"
#include "sextant/launcher/run_supervisor.h"
#include "sextant/model/scenario.h"

namespace sextant::plan {

/// What the command line of `sextant run` asks; "auto" and empty leave it to the plan.
struct RunRequest {
  std::string scenario;            // the scenario file
  std::string out;                 // the output directory
  std::optional<Mode> mode;        // --mode: overrides runtime.mode
  std::optional<int> domain;       // --domain: else SEXTANT_DOMAIN, else runtime.domain
  std::string profile_file;        // empty: dds::default_profile_file()
  std::string profile;
  double start_timeout_s = 0.0;    // 0: default_start_timeout_s(agents)
  bool record_commands = false;
  bool no_mcap = false;            // --no-mcap: the world writes no run.mcap
  bool kill_processes = false;     // scripted kills end the agent's process (realtime only)
  bool quiet = false;
  bool json = false;
  std::string scheduling = "auto";  // auto, normal, batch
  int rt_priority = 0;             // SCHED_RR priority; 0: scheduling (see rt_permitted)
  bool rt_permitted = true;        // whether SCHED_RR may be used here (the caller probes it)
  std::string agent_program;       // empty: sextant-agent
  std::string world_program;       // empty: sextant-world beside the running program
  bool secure = false;             // --secure (security_dir: its set, or empty: the run's own)
  std::string discovery = "auto";  // auto, simple, server
  std::string discovery_address;
  std::string topics = "auto";     // auto, shared, per-agent
};

/// A run resolved: every choice made, every check passed.
struct RunPlan {
  Scenario scenario;  // runtime.mode and runtime.domain as the run has them
  Mode mode = Mode::kLockstep;
  int domain = 0;
  bool discovery_server = false;   // the world is the run's discovery server
  dds::TopicLayout topics = dds::TopicLayout::kShared;
  double start_timeout_s = 60.0;
  launcher::Scheduling scheduling;
  std::string profile_file;        // resolved
  std::string agent_program;       // absolute; empty: sextant-agent (beside the running program)
  std::uint64_t run_id = 0;
};

/// Above this many agents discovery `auto` is the world's discovery server.
constexpr int kDiscoveryServerAbove = 32;
double default_start_timeout_s(int agents);

/// Loads the scenario and resolves `request` against it and the environment; throws
/// InputError naming the option for any request that cannot run (a mode, fault or topic
/// combination, a domain whose ports do not fit, an agent program that is not executable).
RunPlan resolve(const RunRequest& request);

/// The command lines of the run's processes (the world's, one per agent) writing into
/// `request.out`, with `security_dir` (empty: a plain run) the credentials of every process.
launcher::RunPlan processes(const RunPlan& plan, const RunRequest& request,
                            const std::string& security_dir);

/// The world's scenario: the file with the plan's mode and domain, which `sextant run` gives
/// sextant-world on its command line (`mode` "lockstep" or "realtime", `domain`); a world
/// started without them resolves them as resolve() does (the scenario's mode; SEXTANT_DOMAIN,
/// else the scenario's domain).
Scenario world_scenario(const std::string& path, const std::string& mode,
                        std::optional<int> domain);

}  // namespace sextant::plan
