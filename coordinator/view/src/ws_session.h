#pragma once
// One client of the Foxglove WebSocket protocol (foxglove.websocket.v1) on a ViewServer, on its
// I/O thread: the handshake, serverInfo and advertise on connecting, subscribe and unsubscribe
// (a new subscription gets its channel's latest messages first), the refusal of client
// publishing and service calls, a client that breaks the protocol told why and disconnected,
// and the queue of frames written to the client.

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <string>

#include "server_state.h"
#include "sextant/view/foxglove_protocol.h"

namespace sextant::view {

struct Frame {
  std::shared_ptr<const std::string> data;
  bool text = false;
  bool message_data = false;  // may be dropped for a slow client
};

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, std::shared_ptr<Impl> server)
      : ws_(std::move(socket)), server_(std::move(server)) {}

  void accept(http::request<http::string_body> request);

  /// Queues a frame; drops message data while this client is too far behind.
  void send(Frame frame);

  void on_message(std::uint32_t channel_id, std::uint64_t log_time_ns,
                  const std::shared_ptr<const std::string>& payload);

  void close();

 private:
  void on_accept(beast::error_code error);
  void read();
  void on_read(beast::error_code error);
  void handle(const Subscribe& s);
  void handle(const Unsubscribe& u);
  void handle(const Refused& r);
  void write_next();
  void on_write(beast::error_code error);
  void close_after_queue();
  void do_close();
  void drain();
  void leave();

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

}  // namespace sextant::view
