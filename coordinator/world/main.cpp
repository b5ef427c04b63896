// sextant-world: the simulated world process of `sextant run`. Wiring only: WorldNode over a
// DdsWorldTransport does the work.
#include <CLI/CLI.hpp>

#include "sextant/app/main.h"
#include "sextant/app/progress.h"
#include "sextant/base/error.h"
#include "sextant/dds/options.h"
#include "sextant/formats/scenario_file.h"
#include "sextant/world/dds_transport.h"
#include "sextant/world/world_node.h"

int main(int argc, char** argv) {
  namespace app = sextant::app;
  namespace dds = sextant::dds;
  namespace world = sextant::world;
  CLI::App cli{"sextant-world: the simulated world of a distributed Sextant run",
               "sextant-world"};
  std::string scenario_path;
  std::string mode;
  dds::ParticipantCli participant;
  world::WorldOptions options;
  cli.add_option("scenario", scenario_path, "Scenario file (YAML)")->required();
  cli.add_option("--out", options.out_dir, "Output directory")->required();
  cli.add_option("--run-id", options.run, "Nonce of this run (agents answer only to it)");
  cli.add_option("--mode", mode, "Override runtime.mode")->check(
      CLI::IsMember({"lockstep", "realtime"}));
  cli.add_option("--start-timeout", options.start_timeout_s,
                 "Seconds to wait for every agent to match");
  cli.add_option("--launch-time-ns", options.launch_time_ns,
                 "Launcher start (ns since the epoch), for the start-up time");
  cli.add_flag("--quiet", options.quiet, "No progress lines");
  bool json = false;
  cli.add_flag("--json", json,
               "Progress lines as JSON on stderr (`sextant run --json`; docs/cli.md)");
  cli.add_flag("--record-commands", options.record_commands,
               "Write every applied body-frame command to OUT/commands.csv");
  bool no_mcap = false;
  cli.add_flag("--no-mcap", no_mcap, "Do not write OUT/run.mcap (docs/recording.md)");
  cli.add_option("--control-fd", options.control_fd,
                 "Tell the launcher of scripted kills and restarts on this descriptor "
                 "(`sextant run --kill-processes`)")
      ->check(CLI::NonNegativeNumber);
  dds::add_participant_options(cli, participant, "the scenario's runtime.domain");
  return app::run(cli, argc, argv, [&] {
    dds::apply_log_options(participant, "world");
    if (json) options.progress = app::ProgressFormat::kJson;
    options.mcap = !no_mcap;
    const std::atomic<bool>& stop = app::stop_on_signals();
    sextant::Scenario scenario = sextant::load_scenario(scenario_path);
    if (!mode.empty()) scenario.runtime.mode = sextant::parse_mode(mode, "--mode");
    participant.participant.domain = dds::resolve_domain(participant.domain, scenario.runtime.domain);
    if (participant.participant.discovery == dds::Discovery::kClient) {
      throw sextant::InputError("--discovery client: the world is the run's discovery server "
                                "(--discovery server) or discovers by simple");
    }
    options.discovery = dds::discovery_name(participant.participant.discovery);
    options.topics = dds::topic_layout_name(participant.participant.layout());
    world::WorldNode node(scenario, options, [&](world::WorldEvents& events) {
      return std::make_unique<world::DdsWorldTransport>(scenario, participant.participant,
                                                        options.run, events);
    });
    return node.run(stop);
  });
}
