#pragma once
// RunChannels on a thread of its own, so that encoding and compressing a run's channels stay
// off the step's critical path: each call copies what it records into a queue and returns; the
// thread encodes it (channels.h) and writes it to the sink (for run.mcap: the McapWriter,
// which compresses its chunks there too), in the order the calls were made.
//
// Safe to call from several threads (the world's step thread and the middleware's receive
// threads). When more than `max_queued_bytes` wait, a call waits for the thread: nothing is
// ever dropped, the recording only slows the run down if it cannot keep up.
//
// The callers do not wake the thread for every item: a DDS sample (hundreds per step at 256
// agents) only joins the queue; a row, an event or metadata (once per recorded step), a queue
// a quarter full, or finish() wakes it, and it then takes everything queued at once. So a step
// costs its callers one wake-up of this thread, not one per sample (docs/performance.md,
// "Recording").

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <variant>

#include "sextant/record/channels.h"

namespace sextant::record {

class RecordingThread {
 public:
  /// Adds the run's channels to `sink` (on this thread), then starts the thread. `sink` must
  /// outlive this; it is used only by the thread until finish() returns.
  RecordingThread(ChannelSink& sink, RunInfo run, std::size_t max_queued_bytes = 64u << 20);
  ~RecordingThread();  // finish()
  RecordingThread(const RecordingThread&) = delete;
  RecordingThread& operator=(const RecordingThread&) = delete;

  void row(Row row, std::uint64_t publish_time_ns = 0);
  void event(nlohmann::json line, double t, std::uint64_t publish_time_ns = 0);
  void sensing(double t, std::string cdr, std::uint64_t publish_time_ns = 0);
  void command(double t, std::string cdr, std::uint64_t publish_time_ns = 0);
  void metadata(std::string name, std::map<std::string, std::string> entries);

  /// Writes everything queued and ends the thread (once; later calls return the same). Returns
  /// what went wrong in the sink (the first exception's message; later work was skipped), or
  /// "" when all was written.
  std::string finish();

  /// How many times a call woke the thread (which then takes all that is queued).
  std::uint64_t wake_ups() const;

 private:
  struct RowItem {
    Row row;
    std::uint64_t publish;
  };
  struct EventItem {
    nlohmann::json line;
    double t;
    std::uint64_t publish;
  };
  struct SampleItem {
    bool sensing;
    double t;
    std::string cdr;
    std::uint64_t publish;
  };
  struct MetadataItem {
    std::string name;
    std::map<std::string, std::string> entries;
  };
  using Item = std::variant<RowItem, EventItem, SampleItem, MetadataItem>;

  /// `wake`: the thread is woken for this item (a row, event or metadata), not only queued.
  void push(Item item, std::size_t bytes, bool wake);
  void loop();
  void write(Item& item);  // on the thread

  RunChannels channels_;
  const std::size_t max_queued_bytes_;
  mutable std::mutex mutex_;
  std::condition_variable work_;  // the thread waits on it: woken_ or stopping_
  std::condition_variable room_;  // callers wait on it while the queue is over the bound
  std::deque<Item> queue_;
  std::size_t queued_bytes_ = 0;  // queued, or taken by the thread and not yet written
  bool woken_ = false;            // the thread has work to take
  int callers_waiting_ = 0;       // callers waiting on room_
  std::uint64_t wake_ups_ = 0;
  bool stopping_ = false;
  bool finished_ = false;
  std::string error_;
  std::thread thread_;  // last: started once everything above is made
};

}  // namespace sextant::record
