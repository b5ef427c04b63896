#pragma once
// The state of a ViewServer that its parts share (server.cpp: the listening socket, the channels
// and their latest messages, the public calls; http_session.cpp and http_routes.cpp: the HTTP
// side; ws_session.cpp: the Foxglove WebSocket protocol). The I/O thread owns what it marks.

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "sextant/view/server.h"

namespace sextant::view {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

class WsSession;

struct ViewServer::Impl : std::enable_shared_from_this<ViewServer::Impl> {
  ServerOptions options;
  std::vector<Channel> channels;
  std::map<std::uint32_t, std::size_t> channel_index;
  PlaybackControl* control = nullptr;
  std::function<nlohmann::json()> live_info;
  std::mutex channels_mutex;
  std::uint32_t next_channel_id = 0;  // under channels_mutex
  std::string server_info_text;
  std::string advertise_text;

  net::io_context io{1};
  tcp::acceptor acceptor{io};
  std::thread thread;
  std::atomic<bool> running{false};
  int port = 0;

  // I/O thread only:
  std::set<std::shared_ptr<WsSession>> sessions;
  struct Latest {
    std::uint64_t log_time_ns = 0;
    std::vector<std::pair<std::uint64_t, std::shared_ptr<const std::string>>> payloads;
    std::map<std::string, std::size_t> by_key;  // key value -> index into payloads
  };
  std::map<std::uint32_t, Latest> latest;

  std::atomic<std::size_t> pending{0};
  std::atomic<std::size_t> connected{0};
  std::atomic<std::size_t> protocol_errors{0};

  void accept();
  void on_publish(std::uint32_t channel_id, std::uint64_t log_time_ns,
                  std::shared_ptr<const std::string> payload);
  http::response<http::string_body> handle_http(const http::request<http::string_body>& request);
  http::response<http::string_body> playback(const http::request<http::string_body>& request);
};

using Impl = ViewServer::Impl;

}  // namespace sextant::view
