#pragma once
// The replay of `sextant view RUN_DIR | run.mcap`: a clock over a recording that sends its
// messages to the server in log-time order at `speed` times real time, with play, pause, seek
// and speed (the page's controls, through /api/playback). A seek reads the recording through
// its index (Recording::latest_at, Recording::messages_from): it never scans the file.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "sextant/view/foxglove_protocol.h"
#include "sextant/view/server.h"

namespace sextant::view {

struct RecordedMessage {
  std::uint32_t channel_id = 0;
  std::uint64_t log_time_ns = 0;
  std::string payload;
};

/// What the player reads: a recording's channels and its messages by log time.
class Recording {
 public:
  class Cursor {
   public:
    virtual ~Cursor() = default;
    /// The next message in log-time order, nothing at the end.
    virtual std::optional<RecordedMessage> next() = 0;
  };
  virtual ~Recording() = default;
  virtual std::vector<Channel> channels() const = 0;
  virtual std::uint64_t start_ns() const = 0;
  virtual std::uint64_t end_ns() const = 0;
  /// The messages with log time > after_ns (or all, when nothing), in log-time order.
  virtual std::unique_ptr<Cursor> messages_after(std::optional<std::uint64_t> after_ns) = 0;
  /// For every channel, its messages of the greatest log time <= t_ns (the state at t).
  virtual std::vector<RecordedMessage> latest_at(std::uint64_t t_ns) = 0;
};

class Player : public PlaybackControl {
 public:
  /// Paused at the recording's start, whose messages are the server's latest.
  Player(Recording& recording, ViewServer& server, double speed = 1.0);
  ~Player() override;
  Player(const Player&) = delete;
  Player& operator=(const Player&) = delete;

  void play();
  void pause();
  /// Moves to t (seconds of log time, within the recording): the state at t is sent at once.
  void seek(double t_s);
  void set_speed(double speed);
  /// Seconds of wall time the last seek took (reading the state at t through the index).
  double last_seek_s() const;
  bool playing() const;
  /// True once the last message was sent (and until a seek or play).
  bool at_end() const;

  nlohmann::json state() override;
  nlohmann::json command(const nlohmann::json& request) override;

 private:
  void run();
  void seek_locked(std::uint64_t t_ns);
  void anchor_locked();

  Recording& recording_;
  ViewServer& server_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::unique_ptr<Recording::Cursor> cursor_;
  std::optional<RecordedMessage> next_;
  std::uint64_t position_ns_ = 0;
  std::uint64_t anchor_ns_ = 0;
  std::chrono::steady_clock::time_point anchor_wall_;
  double speed_ = 1.0;
  double seek_s_ = 0.0;
  bool playing_ = false;
  bool at_end_ = false;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace sextant::view
