// `sextant view SOURCE`: watch a run in a web page and in Foxglove (docs/view.md). An HTTP +
// WebSocket server on 127.0.0.1:8765 by default serves the page and the run's channels over
// the Foxglove WebSocket protocol: replayed from a run directory or a run.mcap (play, pause,
// seek, speed), or live from a running formation's DDS domain (`--domain D`, read-only).
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "cli.h"
#include "sextant/app/files.h"
#include "sextant/app/main.h"
#include "sextant/base/error.h"
#include "sextant/view/player.h"
#include "sextant/view/recorded_channels.h"
#include "sextant/view/server.h"
#ifdef SEXTANT_HAVE_DDS
#include "sextant/dds/security.h"
#include "sextant/formats/scenario_file.h"
#include "sextant/model/record.h"
#include "sextant/view/live_source.h"
#endif

namespace sextant::cli {

namespace {

struct ViewOptions {
  std::string source;
  int port = 8765;
  std::string bind = "127.0.0.1";
  double speed = 1.0;
  bool play = false;
  bool allow_truncated = false;
  std::string web;
  std::optional<int> domain;
  std::string scenario;
  std::string run_dir;
  std::string profile_file;
  std::string profile;
  std::string security_dir;
  std::string identity;
  std::string discovery = "simple";
  std::string discovery_address;
};

/// The recording of SOURCE: DIR/run.mcap of a run directory, or the .mcap file itself.
std::string recording_path(const std::string& source) {
  std::error_code error;
  if (std::filesystem::is_directory(source, error)) {
    const std::string path = (std::filesystem::path(source) / "run.mcap").string();
    if (!std::filesystem::is_regular_file(path, error)) {
      throw InputError(source + ": not a run directory (it has no run.mcap; `sextant sim` and "
                                "`sextant run` write one into --out)");
    }
    return path;
  }
  if (!std::filesystem::exists(source, error)) {
    throw InputError(source + ": no such file or directory (give a run directory or a run.mcap)");
  }
  return source;
}

std::string print_bind(const view::ViewServer& server) {
  std::string line = "view: serving " + server.url() + " (the page; Foxglove: open ws://" +
                     server.url().substr(7);
  line.pop_back();  // the URL's "/"
  line += ")";
  if (server.bind() != "127.0.0.1" && server.bind() != "::1" && server.bind() != "localhost") {
    line += "\nview: listening on " + server.bind() +
            ", not loopback only: other hosts can watch this run (read-only)";
  }
  return line;
}

view::ServerOptions server_options(const ViewOptions& options, nlohmann::json metadata) {
  view::ServerOptions s;
  s.bind = options.bind;
  s.port = options.port;
  s.web_root = options.web.empty() ? (app::data_dir() / "web").string() : options.web;
  if (!std::filesystem::is_regular_file(std::filesystem::path(s.web_root) / "index.html")) {
    throw InputError("--web " + s.web_root + ": the page is not there (no index.html)");
  }
  s.metadata = std::move(metadata);
  return s;
}

void wait_for_signal(const std::function<void()>& each_poll = {}) {
  const std::atomic<bool>& stop = app::stop_on_signals();
  while (!stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (each_poll) each_poll();
  }
}

int replay(const ViewOptions& options) {
  const std::string path = recording_path(options.source);
  view::McapRecording recording(path);
  const record::McapReader& reader = recording.reader();
  if (!reader.complete() && !options.allow_truncated) {
    throw InputError(path + ": the recording is cut short (no summary: its run did not end; " +
                     std::to_string(reader.chunks().size()) +
                     " complete chunks kept); give --allow-truncated to replay what it has");
  }
  if (reader.message_count() == 0) throw InputError(path + ": the recording has no messages");
  nlohmann::json metadata = nlohmann::json::object();
  for (const auto& [key, value] : reader.metadata("sextant.run")) metadata[key] = value;
  metadata["source"] = "replay";
  metadata["recording"] = path;
  view::ViewServer server(server_options(options, metadata), recording.channels());
  view::Player player(recording, server, options.speed);
  // The server's controls are the player: made before the first client can connect.
  server.set_control(&player);
  server.start();
  std::cout << print_bind(server) << "\nview: replaying " << path << " ("
            << reader.message_count() << " messages, t = "
            << static_cast<double>(recording.start_ns()) * 1e-9 << " .. "
            << static_cast<double>(recording.end_ns()) * 1e-9 << " s"
            << (reader.complete() ? "" : ", cut short") << "); "
            << (options.play ? "playing" : "paused: press play in the page") << "; Ctrl-C to stop"
            << std::endl;
  if (options.play) player.play();
  wait_for_signal();
  server.stop();
  return 0;
}

#ifdef SEXTANT_HAVE_DDS
int live(const ViewOptions& options) {
  view::LiveOptions live;
  dds::ParticipantOptions& p = live.participant;
  p.domain = dds::resolve_domain(options.domain, 0);
  p.name = "sextant-view";
  p.profile_file = options.profile_file;
  p.profile = options.profile;
  p.security_dir = options.security_dir;
  p.identity = options.identity.empty() ? dds::security::kMonitorIdentity : options.identity;
  p.discovery = dds::parse_discovery(options.discovery, "--discovery");
  p.discovery_address = options.discovery_address;
  if (!options.scenario.empty()) {
    const Scenario scenario = load_scenario(options.scenario);
    live.run = run_info(scenario, mode_name(scenario.runtime.mode), false);
  }
  if (!options.run_dir.empty()) live.events_path = options.run_dir + "/events.jsonl";
  view::LiveView view(server_options(options, {{"source", "live"}}), std::move(live));
  std::cout << print_bind(view.server()) << "\nview: watching DDS domain " << p.domain
            << (p.secure() ? " (secure, identity " + p.identity + ")" : "") << "; Ctrl-C to stop"
            << std::endl;
  bool said = false;
  wait_for_signal([&] {
    if (!said && view.source().finished()) {
      said = true;
      std::cout << "view: the run finished (" << view.source().rows()
                << " states shown); still serving" << std::endl;
    }
  });
  return 0;
}
#endif

}  // namespace

#ifdef SEXTANT_HAVE_DDS
struct RunView {
  std::unique_ptr<view::LiveView> view;
};

std::shared_ptr<RunView> start_run_view(const RunViewOptions& options) {
  ViewOptions o;
  if (!options.port.empty()) {
    try {
      std::size_t end = 0;
      o.port = std::stoi(options.port, &end);
      if (end != options.port.size() || o.port < 0 || o.port > 65535) throw std::out_of_range("");
    } catch (const std::exception&) {
      throw InputError("--view " + options.port + ": not a TCP port (0..65535)");
    }
  }
  view::LiveOptions live;
  dds::ParticipantOptions& p = live.participant;
  p.domain = options.domain;
  p.name = "sextant-view";
  p.profile_file = options.profile_file;
  p.profile = options.profile;
  p.security_dir = options.security_dir;
  p.identity = dds::security::kMonitorIdentity;
  if (options.discovery_client) {
    p.discovery = dds::Discovery::kClient;
    p.discovery_address = options.discovery_address;
  }
  const Scenario scenario = load_scenario(options.scenario_file);
  live.run = run_info(scenario, options.mode, false);
  live.events_path = options.out + "/events.jsonl";
  std::error_code ignored;
  std::filesystem::remove(live.events_path, ignored);  // an earlier run's: the world writes anew
  auto handle = std::make_shared<RunView>();
  handle->view =
      std::make_unique<view::LiveView>(server_options(o, {{"source", "live"}}), std::move(live));
  std::cout << print_bind(handle->view->server()) << std::endl;
  return handle;
}
#endif

void add_view(CLI::App& app, Context& context) {
  auto options = std::make_shared<ViewOptions>();
  CLI::App* cmd = app.add_subcommand(
      "view", "Watch a run in a web page and in Foxglove: replay a run directory or run.mcap, "
              "or join a running formation (--domain); docs/view.md");
  cmd->add_option("source", options->source, "A run directory (its run.mcap) or a .mcap file");
  cmd->add_option("--port", options->port, "TCP port of the page and the WebSocket (default 8765; 0: any free port)")
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--bind", options->bind,
                  "Address to listen on (default 127.0.0.1; another address lets other hosts watch)");
  cmd->add_option("--speed", options->speed, "Replay speed, a factor of real time (default 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--play", options->play, "Start the replay at once (default: paused at the start)");
  cmd->add_flag("--allow-truncated", options->allow_truncated,
                "Replay a recording cut short (its complete chunks) instead of refusing it");
  cmd->add_option("--web", options->web, "Directory of the page (default share/sextant/web)");
#ifdef SEXTANT_HAVE_DDS
  cmd->add_option("--domain", options->domain,
                  "Live: join the running formation on this DDS domain (read-only)");
  cmd->add_option("--scenario", options->scenario,
                  "Live: the run's scenario (its graph and target: edges and the ghost)");
  cmd->add_option("--run-dir", options->run_dir,
                  "Live: the run's --out directory, whose events.jsonl the event log follows");
  cmd->add_option("--profile-file", options->profile_file, "Fast DDS XML profile file");
  cmd->add_option("--profile", options->profile, "Participant profile name");
  cmd->add_option("--secure", options->security_dir,
                  "Live: DDS-Security with the credential set in DIR (identity monitor)");
  cmd->add_option("--identity", options->identity, "Identity in that set (default monitor)");
  cmd->add_option("--discovery", options->discovery,
                  "simple (default), or client of the run's discovery server (docs/runtime.md)")
      ->check(CLI::IsMember({"simple", "client"}));
  cmd->add_option("--discovery-address", options->discovery_address,
                  "ADDRESS[:PORT] of that server");
#endif
  cmd->callback([options, &context] {
    const bool live_source = options->domain.has_value();
    if (live_source == !options->source.empty()) {
      throw InputError("sextant view: give a run directory or run.mcap to replay, or --domain D "
                       "to watch a running formation (one of the two)");
    }
#ifdef SEXTANT_HAVE_DDS
    if (live_source) {
      context.exit_code = live(*options);
      return;
    }
#endif
    context.exit_code = replay(*options);
  });
}

}  // namespace sextant::cli
