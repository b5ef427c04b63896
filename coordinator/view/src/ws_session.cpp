#include "ws_session.h"

#include <spdlog/spdlog.h>

#include <exception>
#include <variant>

namespace sextant::view {

namespace {

/// A client with this much queued and unwritten is too slow for a live view: its message data
/// is dropped (counted, logged once) until it catches up; a replay waits instead.
constexpr std::size_t kMaxQueuedBytes = std::size_t{256} << 20;
constexpr std::size_t kMaxClientFrame = std::size_t{1} << 20;  // what a client may send

}  // namespace

void WsSession::accept(http::request<http::string_body> request) {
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

void WsSession::send(Frame frame) {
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

void WsSession::on_message(std::uint32_t channel_id, std::uint64_t log_time_ns,
                           const std::shared_ptr<const std::string>& payload) {
  for (const auto& [subscription, channel] : subscriptions_) {
    if (channel != channel_id) continue;
    send({std::make_shared<const std::string>(message_data(subscription, log_time_ns, *payload)),
          false, true});
  }
}

void WsSession::close() {
  if (closed_) return;
  closed_ = true;
  beast::error_code ignored;
  beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
  beast::get_lowest_layer(ws_).socket().close(ignored);
}

void WsSession::on_accept(beast::error_code error) {
  if (error) return;  // not a WebSocket handshake after all: nothing to undo
  server_->sessions.insert(shared_from_this());
  ++server_->connected;
  spdlog::debug("view: client {} connected", peer_);
  send({std::make_shared<const std::string>(server_->server_info_text), true, false});
  send({std::make_shared<const std::string>(server_->advertise_text), true, false});
  read();
}

void WsSession::read() {
  ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code error, std::size_t) {
    self->on_read(error);
  });
}

void WsSession::on_read(beast::error_code error) {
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

void WsSession::handle(const Subscribe& s) {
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

void WsSession::handle(const Unsubscribe& u) {
  for (const std::uint32_t id : u.subscription_ids) subscriptions_.erase(id);
}

void WsSession::handle(const Refused& r) {
  send({std::make_shared<const std::string>(status(
            StatusLevel::kError,
            "sextant view is read-only: " + r.what + " refused (it watches a run, never steers one)")),
        true, false});
}

void WsSession::write_next() {
  writing_ = true;
  ws_.text(queue_.front().text);
  ws_.async_write(net::buffer(*queue_.front().data),
                  [self = shared_from_this()](beast::error_code error, std::size_t) {
                    self->on_write(error);
                  });
}

void WsSession::on_write(beast::error_code error) {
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

void WsSession::close_after_queue() {
  closing_ = true;
  if (!writing_) do_close();
}

void WsSession::do_close() {
  ws_.async_close(websocket::close_reason(websocket::close_code::policy_error, "protocol error"),
                  [self = shared_from_this()](beast::error_code) {
                    self->drain();
                    self->leave();
                  });
}

void WsSession::drain() {
  for (const Frame& f : queue_) {
    queued_ -= f.data->size();
    server_->pending -= f.data->size();
  }
  queue_.clear();
}

void WsSession::leave() {
  if (left_) return;
  left_ = true;
  if (server_->sessions.erase(shared_from_this()) > 0) --server_->connected;
  spdlog::debug("view: client {} left", peer_);
}

}  // namespace sextant::view
