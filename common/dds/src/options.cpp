#include "sextant/dds/options.h"

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

namespace sextant::dds {

void add_participant_options(CLI::App& app, ParticipantCli& options,
                             const std::string& domain_default) {
  app.add_option("--domain", options.domain,
                 "DDS domain id (default: SEXTANT_DOMAIN, else " + domain_default + ")");
  app.add_option("--profile-file", options.participant.profile_file,
                 "Fast DDS XML profile file (default: profiles/loopback.xml of the data "
                 "directory)");
  app.add_option("--profile", options.participant.profile,
                 std::string("Participant profile name in that file (default ") +
                     kDefaultProfile + ")");
  app.add_option("--max-peer-id", options.participant.max_peer_id,
                 "Announce only to participant ids 0..N of each initial peer (default: the "
                 "profile's range)")
      ->check(CLI::Range(-1, 30000));
  app.add_option_function<std::string>(
         "--discovery",
         [&options](const std::string& name) {
           options.participant.discovery = parse_discovery(name, "--discovery");
         },
         "simple (default), or through the run's discovery server: server (the world), "
         "client (every other participant); docs/runtime.md")
      ->check(CLI::IsMember({"simple", "server", "client"}));
  app.add_option_function<std::string>(
         "--topics",
         [&options](const std::string& name) {
           options.participant.topics = parse_topic_layout(name, "--topics");
         },
         "shared (default): one command, status and spec topic for all agents, keyed by "
         "agent; per-agent: one of each per agent (always so when --secure); docs/runtime.md")
      ->check(CLI::IsMember({"shared", "per-agent"}));
  app.add_option("--discovery-address", options.participant.discovery_address,
                 "ADDRESS[:PORT] where the discovery server listens (server) or is found "
                 "(client); default 127.0.0.1 at the world's metatraffic port of the domain");
  app.add_option("--secure", options.participant.security_dir,
                 "DDS-Security with the credential set in DIR (`sextant security init`; "
                 "docs/security.md)");
  app.add_option("--identity", options.participant.identity,
                 "Identity in that set (identities/NAME.pem; default: the program's role)");
  app.add_option("--log-level", options.log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
}

void apply_log_options(const ParticipantCli& options, const std::string& program) {
  spdlog::set_level(spdlog::level::from_str(options.log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [" + program + "] [%l] %v");
}

}  // namespace sextant::dds
