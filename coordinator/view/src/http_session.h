#pragma once
// One HTTP connection to a ViewServer, on its I/O thread: reads its requests (keep-alive, with
// limits on the header, the body and the time), answers each with what Impl::handle_http says,
// and hands a WebSocket upgrade that offers foxglove.websocket.v1 to a WsSession (one that does
// not is refused).

#include <memory>
#include <optional>
#include <string>

#include "server_state.h"

namespace sextant::view {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, std::shared_ptr<Impl> server)
      : stream_(std::move(socket)), server_(std::move(server)) {}

  void run() { read(); }

  static http::response<http::string_body> error_response(
      const http::request<http::string_body>& request, http::status code,
      const std::string& text);

 private:
  void read();
  void on_read(beast::error_code error);
  void respond(http::response<http::string_body> response);

  beast::tcp_stream stream_;
  std::shared_ptr<Impl> server_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<http::response<http::string_body>> response_;
};

}  // namespace sextant::view
