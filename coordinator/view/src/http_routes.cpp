// What the server answers over HTTP: the replay's controls (/api/playback), a live view's recent
// publish times (/api/live), and the page's files from the web directory (GET /).

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "http_session.h"
#include "sextant/base/error.h"
#include "server_state.h"

namespace sextant::view {

namespace {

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

}  // namespace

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

}  // namespace sextant::view
