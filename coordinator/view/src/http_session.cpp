#include "http_session.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <sstream>

#include "ws_session.h"

namespace sextant::view {

namespace {

constexpr std::size_t kMaxRequestBody = std::size_t{64} << 10;  // POST /api/playback

}  // namespace

void HttpSession::read() {
  parser_.emplace();
  parser_->body_limit(kMaxRequestBody);
  parser_->header_limit(16 << 10);
  stream_.expires_after(std::chrono::seconds(30));
  http::async_read(stream_, buffer_, *parser_,
                   [self = shared_from_this()](beast::error_code error, std::size_t) {
                     self->on_read(error);
                   });
}

void HttpSession::on_read(beast::error_code error) {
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

void HttpSession::respond(http::response<http::string_body> response) {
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

http::response<http::string_body> HttpSession::error_response(
    const http::request<http::string_body>& request, http::status code,
    const std::string& text) {
  http::response<http::string_body> response{code, request.version()};
  response.set(http::field::content_type, "text/plain; charset=utf-8");
  response.keep_alive(request.keep_alive());
  response.body() = text;
  return response;
}

}  // namespace sextant::view
