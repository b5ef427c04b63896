#pragma once
// The HTTP + WebSocket server of `sextant view` (Boost.Beast): one port serves the page's
// files (GET /, the web directory installed under share/sextant/web), the replay's controls
// (GET/POST /api/playback) and the Foxglove WebSocket protocol (foxglove.websocket.v1, a
// WebSocket upgrade on any path). One I/O thread does all socket work; publish() and time()
// may be called from any thread.
//
// Read-only: what a client sends is subscriptions; publishing, service calls and parameters
// are refused with a status message, and a client that breaks the protocol (garbage, unknown
// ops) is told why and disconnected while the server goes on.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "sextant/view/foxglove_protocol.h"

namespace sextant::view {

struct ServerOptions {
  std::string bind = "127.0.0.1";  // the address to listen on (--bind)
  int port = 8765;                 // 0: any free port (port() tells which)
  std::string web_root;            // directory of index.html and its files
  std::string name = "sextant view";
  bool has_time = true;            // advertise the `time` capability and send time frames
  nlohmann::json metadata = nlohmann::json::object();  // serverInfo.metadata
};

/// What answers /api/playback: a replay's player. state() is its JSON state; command() carries
/// out {"op": "play" | "pause" | "seek", "t": seconds, "speed": factor} and throws
/// InputError (-> HTTP 400 with the message) for a bad one. Called on the I/O thread.
class PlaybackControl {
 public:
  virtual ~PlaybackControl() = default;
  virtual nlohmann::json state() = 0;
  virtual nlohmann::json command(const nlohmann::json& request) = 0;
};

class ViewServer {
 public:
  /// Binds and listens at once: throws InputError naming the address when it cannot (a port in
  /// use, an address not of this host). `control` may be null (live: no playback).
  ViewServer(ServerOptions options, std::vector<Channel> channels,
             PlaybackControl* control = nullptr);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  /// Adds a channel (advertised to the clients connected now and to every later one) and
  /// returns its id (channel.id is ignored). Any thread.
  std::uint32_t add_channel(Channel channel);

  /// What answers /api/playback (before start(); null: a live view).
  void set_control(PlaybackControl* control);

  /// What GET /api/live answers (a live view's recent publish times, for measuring latency);
  /// unset: 404. Called on the I/O thread. Before start().
  void set_live_info(std::function<nlohmann::json()> info);

  /// Replaces serverInfo.metadata for the clients that connect from now on (a live run's
  /// description, known once its first sample arrived). Any thread.
  void set_metadata(nlohmann::json metadata);

  /// Starts the I/O thread (accepting clients).
  void start();
  /// Stops it: every connection is dropped. Idempotent; the destructor calls it.
  void stop();

  int port() const;
  const std::string& bind() const;
  /// http://ADDRESS:PORT/
  std::string url() const;

  /// Sends one message of a channel to every subscription of it, and keeps it as the channel's
  /// latest (all messages of the latest log time are kept): a new subscription gets them first.
  void publish(std::uint32_t channel_id, std::uint64_t log_time_ns, std::string payload);
  /// Forgets the latest messages (a replay seeks): the next publish of each channel sets them.
  void clear_latest();
  /// Sends a time frame (the `time` capability) to every client.
  void time(std::uint64_t time_ns);

  /// Bytes queued to clients and not yet written (a replay waits while this is large).
  std::size_t pending_bytes() const;
  /// Clients connected over WebSocket now, and ever disconnected for breaking the protocol.
  std::size_t clients() const;
  std::size_t protocol_errors() const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace sextant::view
