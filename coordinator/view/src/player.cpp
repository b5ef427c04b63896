#include "sextant/view/player.h"

#include <cmath>
#include <stdexcept>

#include "sextant/base/error.h"

namespace sextant::view {

namespace {

/// A replay waits while the clients have this much queued (a fast replay must not outrun them).
constexpr std::size_t kMaxPendingBytes = std::size_t{32} << 20;
constexpr double kMaxSpeed = 1e9;

double seconds(std::uint64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

Player::Player(Recording& recording, ViewServer& server, double speed)
    : recording_(recording), server_(server), speed_(speed) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    seek_locked(recording_.start_ns());
  }
  thread_ = std::thread([this] { run(); });
}

Player::~Player() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void Player::seek_locked(std::uint64_t t_ns) {
  const auto started = std::chrono::steady_clock::now();
  server_.clear_latest();
  for (RecordedMessage& m : recording_.latest_at(t_ns)) {
    server_.publish(m.channel_id, m.log_time_ns, std::move(m.payload));
  }
  server_.time(t_ns);
  cursor_ = recording_.messages_after(t_ns);
  next_ = cursor_->next();
  position_ns_ = t_ns;
  at_end_ = !next_;
  anchor_locked();
  seek_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
}

void Player::anchor_locked() {
  anchor_ns_ = position_ns_;
  anchor_wall_ = std::chrono::steady_clock::now();
}

void Player::play() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (at_end_) seek_locked(recording_.start_ns());  // play at the end: from the start again
    playing_ = true;
    anchor_locked();
  }
  wake_.notify_all();
}

void Player::pause() {
  std::lock_guard<std::mutex> lock(mutex_);
  playing_ = false;
}

void Player::seek(double t_s) {
  const double start = seconds(recording_.start_ns());
  const double end = seconds(recording_.end_ns());
  if (!std::isfinite(t_s) || t_s < start - 1e-9 || t_s > end + 1e-9) {
    throw InputError("seek: t = " + std::to_string(t_s) +
                                " s lies outside the recording (" + std::to_string(start) +
                                " .. " + std::to_string(end) + " s)");
  }
  const std::uint64_t t_ns = std::min<std::uint64_t>(
      recording_.end_ns(),
      std::max<std::uint64_t>(recording_.start_ns(), static_cast<std::uint64_t>(std::llround(t_s * 1e9))));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    seek_locked(t_ns);
  }
  wake_.notify_all();
}

void Player::set_speed(double speed) {
  if (!std::isfinite(speed) || speed <= 0.0 || speed > kMaxSpeed) {
    throw InputError("speed " + std::to_string(speed) +
                                ": must be a positive factor of real time, at most 1e9");
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    speed_ = speed;
    anchor_locked();
  }
  wake_.notify_all();
}

double Player::last_seek_s() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return seek_s_;
}
bool Player::playing() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return playing_;
}
bool Player::at_end() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return at_end_;
}

void Player::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    if (!playing_ || !next_) {
      if (playing_ && !next_) {
        playing_ = false;
        at_end_ = true;
      }
      wake_.wait(lock);
      continue;
    }
    const auto due = anchor_wall_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                        std::chrono::duration<double>(
                                            seconds(next_->log_time_ns - std::min(anchor_ns_, next_->log_time_ns)) / speed_));
    if (std::chrono::steady_clock::now() < due) {
      wake_.wait_until(lock, due);
      continue;  // woken early (pause, seek, speed) or due now: look again
    }
    if (server_.pending_bytes() > kMaxPendingBytes) {
      // The clients are behind: wait for them, then carry on at the same pace from here.
      wake_.wait_for(lock, std::chrono::milliseconds(5));
      anchor_locked();
      continue;
    }
    const std::uint64_t t_ns = next_->log_time_ns;
    if (t_ns != position_ns_) server_.time(t_ns);
    server_.publish(next_->channel_id, t_ns, std::move(next_->payload));
    position_ns_ = t_ns;
    next_ = cursor_->next();
  }
}

nlohmann::json Player::state() {
  std::lock_guard<std::mutex> lock(mutex_);
  return {{"source", "replay"},
          {"playing", playing_},
          {"at_end", at_end_},
          {"t", seconds(position_ns_)},
          {"start", seconds(recording_.start_ns())},
          {"end", seconds(recording_.end_ns())},
          {"speed", speed_},
          {"last_seek_ms", seek_s_ * 1e3}};
}

nlohmann::json Player::command(const nlohmann::json& request) {
  if (!request.is_object() || !request.contains("op") || !request["op"].is_string()) {
    throw InputError("a playback request is {\"op\": \"play\" | \"pause\" | \"seek\" | "
                                "\"speed\", ...}");
  }
  const std::string op = request["op"].get<std::string>();
  const auto number = [&](const char* field) {
    if (!request.contains(field) || !request[field].is_number()) {
      throw InputError(op + ": field " + field + " must be a number");
    }
    return request[field].get<double>();
  };
  if (op == "play") {
    if (request.contains("speed")) set_speed(number("speed"));
    play();
  } else if (op == "pause") {
    pause();
  } else if (op == "seek") {
    seek(number("t"));
  } else if (op == "speed") {
    set_speed(number("speed"));
  } else {
    throw InputError("unknown playback op \"" + op.substr(0, 32) + "\"");
  }
  return state();
}

}  // namespace sextant::view
