#include "sextant/view/server.h"

#include <algorithm>
#include <mutex>
#include <thread>

#include "http_session.h"
#include "sextant/base/error.h"
#include "server_state.h"
#include "ws_session.h"

namespace sextant::view {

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
