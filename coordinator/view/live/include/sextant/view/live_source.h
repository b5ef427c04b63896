#pragma once
// The live source of `sextant view`: a read-only DDS participant on a run's domain (the
// monitor's role: participant ids 100..119, best-effort telemetry reader; under --secure the
// monitor identity, which may read the telemetry only) that turns every telemetry sample of
// the world into a row of the run's channels (record::RunChannels, the encoders of run.mcap)
// on the server. The run's events come from its events.jsonl, followed as it grows, when the
// view knows the run's directory (`sextant run --view`, or `sextant view --domain D --run-dir`).

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "sextant/dds/participant.h"
#include "sextant/record/channels.h"
#include "sextant/view/recorded_channels.h"
#include "sextant/view/server.h"

namespace sextant::view {

struct LiveOptions {
  dds::ParticipantOptions participant;
  /// The run's description (its scenario: graph, target, law); without it the channels are
  /// made from the first telemetry sample (agents and poses, no edges and no target).
  std::optional<record::RunInfo> run;
  /// The run's events.jsonl to follow (empty: no /events, /status from the start only).
  std::string events_path;
};

class LiveSource {
 public:
  /// Joins the domain; throws what the participant throws (DdsError, InputError).
  LiveSource(ViewServer& server, LiveOptions options);
  ~LiveSource();
  LiveSource(const LiveSource&) = delete;
  LiveSource& operator=(const LiveSource&) = delete;

  /// Telemetry samples turned into rows, and samples refused (not of the run's shape).
  std::uint64_t rows() const { return rows_; }
  std::uint64_t refused() const { return refused_; }
  /// The run's last telemetry sample arrived (Telemetry.finished).
  bool finished() const { return finished_; }
  /// The counts and the last rows' [step, log time ns, the world's publish time ns] (the
  /// telemetry sample's source timestamp): GET /api/live, for measuring the view's latency.
  nlohmann::json recent() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  std::atomic<std::uint64_t> rows_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<bool> finished_{false};
};

/// A live view: the server and the live source on it, serving once made (`sextant run --view`,
/// `sextant view --domain`). Throws InputError when the port cannot be had.
class LiveView {
 public:
  LiveView(ServerOptions server, LiveOptions live);
  ViewServer& server() { return server_; }
  LiveSource& source() { return source_; }

 private:
  ViewServer server_;
  LiveSource source_;
};

}  // namespace sextant::view
