#include "sextant/view/server.h"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "sextant/base/error.h"

namespace sextant::view {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

/// A client with this much queued and unwritten is too slow for a live view: its message data
/// is dropped (counted, logged once) until it catches up; a replay waits instead.
constexpr std::size_t kMaxQueuedBytes = std::size_t{256} << 20;
constexpr std::size_t kMaxClientFrame = std::size_t{1} << 20;   // what a client may send
constexpr std::size_t kMaxRequestBody = std::size_t{64} << 10;  // POST /api/playback

std::string mime_type(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  return "application/octet-stream";
}

struct Frame {
  std::shared_ptr<const std::string> data;
  bool text = false;
  bool message_data = false;  // may be dropped for a slow client
};

class WsSession;

}  // namespace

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

namespace {

using Impl = ViewServer::Impl;

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, std::shared_ptr<Impl> server)
      : ws_(std::move(socket)), server_(std::move(server)) {}

  void accept(http::request<http::string_body> request) {
    beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& response) {
      response.set(http::field::sec_websocket_protocol, kSubprotocol);
      response.set(http::field::server, "sextant view");
    }));
    ws_.read_message_max(kMaxClientFrame);
    ws_.auto_fragment(false);
    try {
      peer_ = beast::get_lowest_layer(ws_).socket().remote_endpoint().address().to_string() + ":" +
              std::to_string(beast::get_lowest_layer(ws_).socket().remote_endpoint().port());
    } catch (const std::exception&) {
      peer_ = "?";
    }
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code error) {
      self->on_accept(error);
    });
  }

  /// Queues a frame; drops message data while this client is too far behind.
  void send(Frame frame) {
    if (closing_) return;
    if (frame.message_data && queued_ > kMaxQueuedBytes) {
      if (dropped_++ == 0) {
        spdlog::warn("view: client {} is too slow, dropping its message data", peer_);
      }
      return;
    }
    queued_ += frame.data->size();
    server_->pending += frame.data->size();
    queue_.push_back(std::move(frame));
    if (!writing_) write_next();
  }

  void on_message(std::uint32_t channel_id, std::uint64_t log_time_ns,
                  const std::shared_ptr<const std::string>& payload) {
    for (const auto& [subscription, channel] : subscriptions_) {
      if (channel != channel_id) continue;
      send({std::make_shared<const std::string>(message_data(subscription, log_time_ns, *payload)),
            false, true});
    }
  }

  void close() {
    if (closed_) return;
    closed_ = true;
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
    beast::get_lowest_layer(ws_).socket().close(ignored);
  }

 private:
  void on_accept(beast::error_code error) {
    if (error) return;  // not a WebSocket handshake after all: nothing to undo
    server_->sessions.insert(shared_from_this());
    ++server_->connected;
    spdlog::debug("view: client {} connected", peer_);
    send({std::make_shared<const std::string>(server_->server_info_text), true, false});
    send({std::make_shared<const std::string>(server_->advertise_text), true, false});
    read();
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code error, std::size_t) {
      self->on_read(error);
    });
  }

  void on_read(beast::error_code error) {
    if (error) {
      if (error != websocket::error::closed && error != net::error::eof &&
          error != net::error::operation_aborted && error != net::error::connection_reset) {
        // A frame over the size limit, a broken frame: the protocol is broken.
        ++server_->protocol_errors;
        spdlog::warn("view: client {} disconnected: {}", peer_, error.message());
      }
      leave();
      return;
    }
    const std::string data = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    try {
      const ClientMessage message = ws_.got_text() ? parse_client_text(data)
                                                   : parse_client_binary(data);
      std::visit([this](const auto& m) { handle(m); }, message);
    } catch (const ProtocolError& e) {
      ++server_->protocol_errors;
      spdlog::warn("view: client {} broke the protocol ({}): disconnected", peer_, e.what());
      send({std::make_shared<const std::string>(
                status(StatusLevel::kError, std::string(e.what()) + ": closing the connection")),
            true, false});
      close_after_queue();
      return;
    }
    read();
  }

  void handle(const Subscribe& s) {
    for (const Subscribe::Item& item : s.subscriptions) {
      if (server_->channel_index.count(item.channel_id) == 0) {
        send({std::make_shared<const std::string>(status(
                  StatusLevel::kError, "subscribe: no channel " + std::to_string(item.channel_id))),
              true, false});
        continue;
      }
      if (subscriptions_.count(item.subscription_id) > 0) {
        send({std::make_shared<const std::string>(
                  status(StatusLevel::kError, "subscribe: subscription id " +
                                                  std::to_string(item.subscription_id) +
                                                  " is in use already")),
              true, false});
        continue;
      }
      subscriptions_[item.subscription_id] = item.channel_id;
      // The channel's latest messages first (the formation, the pose now, ...).
      const auto latest = server_->latest.find(item.channel_id);
      if (latest == server_->latest.end()) continue;
      for (const auto& [log_time_ns, payload] : latest->second.payloads) {
        send({std::make_shared<const std::string>(
                  message_data(item.subscription_id, log_time_ns, *payload)),
              false, true});
      }
    }
  }
  void handle(const Unsubscribe& u) {
    for (const std::uint32_t id : u.subscription_ids) subscriptions_.erase(id);
  }
  void handle(const Refused& r) {
    send({std::make_shared<const std::string>(status(
              StatusLevel::kError,
              "sextant view is read-only: " + r.what + " refused (it watches a run, never steers one)")),
          true, false});
  }

  void write_next() {
    writing_ = true;
    ws_.text(queue_.front().text);
    ws_.async_write(net::buffer(*queue_.front().data),
                    [self = shared_from_this()](beast::error_code error, std::size_t) {
                      self->on_write(error);
                    });
  }

  void on_write(beast::error_code error) {
    const std::size_t size = queue_.front().data->size();
    queued_ -= size;
    server_->pending -= size;
    queue_.pop_front();
    if (error) {
      drain();
      leave();
      return;
    }
    if (!queue_.empty()) {
      write_next();
      return;
    }
    writing_ = false;
    if (closing_) do_close();
  }

  void close_after_queue() {
    closing_ = true;
    if (!writing_) do_close();
  }

  void do_close() {
    ws_.async_close(websocket::close_reason(websocket::close_code::policy_error, "protocol error"),
                    [self = shared_from_this()](beast::error_code) {
                      self->drain();
                      self->leave();
                    });
  }

  void drain() {
    for (const Frame& f : queue_) {
      queued_ -= f.data->size();
      server_->pending -= f.data->size();
    }
    queue_.clear();
  }

  void leave() {
    if (left_) return;
    left_ = true;
    if (server_->sessions.erase(shared_from_this()) > 0) --server_->connected;
    spdlog::debug("view: client {} left", peer_);
  }

  websocket::stream<beast::tcp_stream> ws_;
  std::shared_ptr<Impl> server_;
  beast::flat_buffer buffer_;
  std::deque<Frame> queue_;
  std::map<std::uint32_t, std::uint32_t> subscriptions_;  // subscription id -> channel id
  std::size_t queued_ = 0;
  std::size_t dropped_ = 0;
  std::string peer_;
  bool writing_ = false;
  bool closing_ = false;
  bool closed_ = false;
  bool left_ = false;
};

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, std::shared_ptr<Impl> server)
      : stream_(std::move(socket)), server_(std::move(server)) {}

  void run() { read(); }

 private:
  void read() {
    parser_.emplace();
    parser_->body_limit(kMaxRequestBody);
    parser_->header_limit(16 << 10);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code error, std::size_t) {
                       self->on_read(error);
                     });
  }

  void on_read(beast::error_code error) {
    if (error) {
      // The end of a keep-alive connection, a timeout, or bytes that are not HTTP: close.
      if (error != http::error::end_of_stream && error != beast::error::timeout &&
          error != net::error::operation_aborted && error != net::error::connection_reset) {
        ++server_->protocol_errors;
        spdlog::warn("view: a connection that does not speak HTTP ({}): closed", error.message());
      }
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
      return;
    }
    http::request<http::string_body> request = parser_->release();
    if (websocket::is_upgrade(request)) {
      const std::string offered(request[http::field::sec_websocket_protocol]);
      bool foxglove = false;
      std::stringstream tokens(offered);
      for (std::string token; std::getline(tokens, token, ',');) {
        const auto first = token.find_first_not_of(" \t");
        const auto last = token.find_last_not_of(" \t");
        if (first != std::string::npos && token.substr(first, last - first + 1) == kSubprotocol) {
          foxglove = true;
        }
      }
      if (!foxglove) {
        respond(error_response(request, http::status::bad_request,
                               "this WebSocket speaks the subprotocol " +
                                   std::string(kSubprotocol) + " only\n"));
        return;
      }
      std::make_shared<WsSession>(stream_.release_socket(), server_)->accept(std::move(request));
      return;
    }
    respond(server_->handle_http(request));
  }

  void respond(http::response<http::string_body> response) {
    response_ = std::make_shared<http::response<http::string_body>>(std::move(response));
    response_->prepare_payload();
    http::async_write(stream_, *response_,
                      [self = shared_from_this()](beast::error_code error, std::size_t) {
                        if (error || self->response_->need_eof()) {
                          beast::error_code ignored;
                          self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                          return;
                        }
                        self->read();
                      });
  }

 public:
  static http::response<http::string_body> error_response(
      const http::request<http::string_body>& request, http::status code,
      const std::string& text) {
    http::response<http::string_body> response{code, request.version()};
    response.set(http::field::content_type, "text/plain; charset=utf-8");
    response.keep_alive(request.keep_alive());
    response.body() = text;
    return response;
  }

 private:
  beast::tcp_stream stream_;
  std::shared_ptr<Impl> server_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<http::response<http::string_body>> response_;
};

}  // namespace

void Impl::accept() {
  acceptor.async_accept(net::make_strand(io), [self = shared_from_this()](
                                                  beast::error_code error, tcp::socket socket) {
    if (error) {
      if (error == net::error::operation_aborted) return;
    } else {
      std::make_shared<HttpSession>(std::move(socket), self)->run();
    }
    self->accept();
  });
}

void Impl::on_publish(std::uint32_t channel_id, std::uint64_t log_time_ns,
                      std::shared_ptr<const std::string> payload) {
  const auto index = channel_index.find(channel_id);
  if (index == channel_index.end()) return;
  Latest& l = latest[channel_id];
  const std::string& key = channels[index->second].latest_key;
  if (key.empty()) {
    if (l.payloads.empty() || log_time_ns > l.log_time_ns) {
      l.payloads.clear();
      l.log_time_ns = log_time_ns;
    }
    if (log_time_ns == l.log_time_ns) l.payloads.emplace_back(log_time_ns, payload);
  } else {
    std::string value;
    try {
      const nlohmann::json message = nlohmann::json::parse(*payload);
      if (message.is_object() && message.contains(key)) value = message[key].dump();
    } catch (const nlohmann::json::exception&) {
    }
    const auto [it, added] = l.by_key.emplace(value, l.payloads.size());
    if (added) {
      l.payloads.emplace_back(log_time_ns, payload);
    } else {
      l.payloads[it->second] = {log_time_ns, payload};
    }
  }
  // Copy: a session that leaves while we send must not invalidate the iteration.
  const std::vector<std::shared_ptr<WsSession>> now(sessions.begin(), sessions.end());
  for (const auto& session : now) session->on_message(channel_id, log_time_ns, payload);
}

http::response<http::string_body> Impl::playback(const http::request<http::string_body>& request) {
  using Http = HttpSession;
  if (control == nullptr) {
    return Http::error_response(request, http::status::conflict,
                                "a live view: there is no playback to control\n");
  }
  nlohmann::json answer;
  try {
    if (request.method() == http::verb::post) {
      nlohmann::json body;
      try {
        body = nlohmann::json::parse(request.body());
      } catch (const nlohmann::json::exception&) {
        throw InputError("the request body is not JSON");
      }
      answer = control->command(body);
    } else if (request.method() == http::verb::get) {
      answer = control->state();
    } else {
      return Http::error_response(request, http::status::method_not_allowed, "GET or POST\n");
    }
  } catch (const InputError& e) {
    return Http::error_response(request, http::status::bad_request, std::string(e.what()) + "\n");
  }
  http::response<http::string_body> response{http::status::ok, request.version()};
  response.set(http::field::content_type, "application/json");
  response.set(http::field::cache_control, "no-store");
  response.keep_alive(request.keep_alive());
  response.body() = answer.dump();
  return response;
}

http::response<http::string_body> Impl::handle_http(
    const http::request<http::string_body>& request) {
  using Http = HttpSession;
  std::string target(request.target());
  if (const auto query = target.find('?'); query != std::string::npos) target.resize(query);
  if (target == "/api/playback") return playback(request);
  if (target == "/api/live" && live_info) {
    http::response<http::string_body> response{http::status::ok, request.version()};
    response.set(http::field::content_type, "application/json");
    response.set(http::field::cache_control, "no-store");
    response.keep_alive(request.keep_alive());
    response.body() = live_info().dump();
    return response;
  }
  if (request.method() != http::verb::get && request.method() != http::verb::head) {
    return Http::error_response(request, http::status::method_not_allowed,
                                "read-only: GET the page, or speak foxglove.websocket.v1\n");
  }
  if (target == "/") target = "/index.html";
  // Files of the web directory only: no "..", no hidden files, nothing else of the host.
  if (target.empty() || target[0] != '/' || target.find("..") != std::string::npos ||
      target.find("/.") != std::string::npos || target.find('\\') != std::string::npos ||
      target.find('\0') != std::string::npos) {
    return Http::error_response(request, http::status::bad_request, "bad path\n");
  }
  const std::filesystem::path path = std::filesystem::path(options.web_root) / target.substr(1);
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    return Http::error_response(request, http::status::not_found, target + ": not found\n");
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream content;
  content << in.rdbuf();
  http::response<http::string_body> response{http::status::ok, request.version()};
  response.set(http::field::content_type, mime_type(path));
  response.set(http::field::cache_control, "no-cache");
  response.keep_alive(request.keep_alive());
  if (request.method() == http::verb::get) {
    response.body() = content.str();
  } else {
    response.content_length(content.str().size());
  }
  return response;
}

ViewServer::ViewServer(ServerOptions options, std::vector<Channel> channels,
                       PlaybackControl* control)
    : impl_(std::make_shared<Impl>()) {
  Impl& s = *impl_;
  s.options = std::move(options);
  s.channels = std::move(channels);
  for (std::size_t i = 0; i < s.channels.size(); ++i) {
    s.channel_index[s.channels[i].id] = i;
    s.next_channel_id = std::max(s.next_channel_id, s.channels[i].id + 1);
  }
  s.control = control;
  s.server_info_text = server_info(s.options.name, s.options.has_time, s.options.metadata);
  s.advertise_text = advertise(s.channels);
  const std::string where = s.options.bind + ":" + std::to_string(s.options.port);
  if (s.options.port < 0 || s.options.port > 65535) {
    throw InputError("--port " + std::to_string(s.options.port) + ": not a TCP port (0..65535)");
  }
  beast::error_code error;
  const net::ip::address address = net::ip::make_address(s.options.bind, error);
  if (error) throw InputError("--bind " + s.options.bind + ": not an IP address");
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(s.options.port));
  s.acceptor.open(endpoint.protocol(), error);
  if (!error) s.acceptor.set_option(net::socket_base::reuse_address(true), error);
  if (!error) s.acceptor.bind(endpoint, error);
  if (!error) s.acceptor.listen(net::socket_base::max_listen_connections, error);
  if (error) {
    throw InputError("--port " + std::to_string(s.options.port) + ": cannot listen on " + where +
                     ": " + error.message() +
                     (error == net::error::address_in_use ? " (give another --port)" : ""));
  }
  s.port = s.acceptor.local_endpoint().port();
}

ViewServer::~ViewServer() { stop(); }

void ViewServer::set_control(PlaybackControl* control) { impl_->control = control; }
void ViewServer::set_live_info(std::function<nlohmann::json()> info) {
  impl_->live_info = std::move(info);
}

void ViewServer::set_metadata(nlohmann::json metadata) {
  net::post(impl_->io, [impl = impl_, metadata = std::move(metadata)] {
    impl->options.metadata = metadata;
    impl->server_info_text =
        server_info(impl->options.name, impl->options.has_time, impl->options.metadata);
  });
}

std::uint32_t ViewServer::add_channel(Channel channel) {
  std::uint32_t id = 0;
  {
    std::lock_guard<std::mutex> lock(impl_->channels_mutex);
    id = impl_->next_channel_id++;
  }
  channel.id = id;
  net::post(impl_->io, [impl = impl_, channel] {
    impl->channel_index[channel.id] = impl->channels.size();
    impl->channels.push_back(channel);
    impl->advertise_text = advertise(impl->channels);
    const auto frame = std::make_shared<const std::string>(advertise({channel}));
    for (const auto& session : impl->sessions) session->send({frame, true, false});
  });
  return id;
}

void ViewServer::start() {
  if (impl_->running.exchange(true)) return;
  impl_->accept();
  impl_->thread = std::thread([impl = impl_] { impl->io.run(); });
}

void ViewServer::stop() {
  if (!impl_->running.exchange(false)) return;
  net::post(impl_->io, [impl = impl_] {
    beast::error_code ignored;
    impl->acceptor.close(ignored);
    for (const auto& session : impl->sessions) session->close();
    impl->sessions.clear();
    impl->io.stop();
  });
  if (impl_->thread.joinable()) impl_->thread.join();
  // Handlers still queued hold sessions: destroy them now, on this thread.
  impl_->io.restart();
  impl_->io.poll();
}

int ViewServer::port() const { return impl_->port; }
const std::string& ViewServer::bind() const { return impl_->options.bind; }
std::string ViewServer::url() const {
  const bool v6 = impl_->options.bind.find(':') != std::string::npos;
  return "http://" + (v6 ? "[" + impl_->options.bind + "]" : impl_->options.bind) + ":" +
         std::to_string(impl_->port) + "/";
}

void ViewServer::publish(std::uint32_t channel_id, std::uint64_t log_time_ns,
                         std::string payload) {
  auto data = std::make_shared<const std::string>(std::move(payload));
  impl_->pending += data->size();
  net::post(impl_->io, [impl = impl_, channel_id, log_time_ns, data] {
    impl->pending -= data->size();
    impl->on_publish(channel_id, log_time_ns, data);
  });
}

void ViewServer::clear_latest() {
  net::post(impl_->io, [impl = impl_] { impl->latest.clear(); });
}

void ViewServer::time(std::uint64_t time_ns) {
  if (!impl_->options.has_time) return;
  net::post(impl_->io, [impl = impl_, time_ns] {
    auto frame = std::make_shared<const std::string>(time_frame(time_ns));
    const std::vector<std::shared_ptr<WsSession>> now(impl->sessions.begin(),
                                                      impl->sessions.end());
    for (const auto& session : now) session->send({frame, false, true});
  });
}

std::size_t ViewServer::pending_bytes() const { return impl_->pending; }
std::size_t ViewServer::clients() const { return impl_->connected; }
std::size_t ViewServer::protocol_errors() const { return impl_->protocol_errors; }

}  // namespace sextant::view
