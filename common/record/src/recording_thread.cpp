#include "sextant/record/recording_thread.h"

#include <pthread.h>

#include <exception>

namespace sextant::record {

RecordingThread::RecordingThread(ChannelSink& sink, RunInfo run, std::size_t max_queued_bytes)
    : channels_(sink, std::move(run)),
      max_queued_bytes_(max_queued_bytes),
      thread_([this] { loop(); }) {}

RecordingThread::~RecordingThread() { finish(); }

void RecordingThread::push(Item item, std::size_t bytes, bool wake) {
  std::unique_lock<std::mutex> lock(mutex_);
  // Wait while the thread is behind by more than the bound (one item always passes).
  if (!stopping_ && queued_bytes_ > 0 && queued_bytes_ + bytes > max_queued_bytes_) {
    ++callers_waiting_;
    if (!woken_) ++wake_ups_;
    woken_ = true;  // a caller waits: the thread must take the queue
    work_.notify_one();
    room_.wait(lock, [&] {
      return stopping_ || queued_bytes_ == 0 || queued_bytes_ + bytes <= max_queued_bytes_;
    });
    --callers_waiting_;
  }
  if (stopping_) return;  // finished: nothing more is recorded
  queued_bytes_ += bytes;
  queue_.push_back(std::move(item));
  if (!woken_ && (wake || queued_bytes_ >= max_queued_bytes_ / 4)) {
    woken_ = true;
    ++wake_ups_;
    work_.notify_one();
  }
}

void RecordingThread::row(Row row, std::uint64_t publish_time_ns) {
  const std::size_t bytes = sizeof(Row) + 7 * sizeof(double) * static_cast<std::size_t>(row.p_W.cols());
  push(RowItem{std::move(row), publish_time_ns}, bytes, true);
}

void RecordingThread::event(nlohmann::json line, double t, std::uint64_t publish_time_ns) {
  push(EventItem{std::move(line), t, publish_time_ns}, 256, true);
}

void RecordingThread::sensing(double t, std::string cdr, std::uint64_t publish_time_ns) {
  const std::size_t bytes = sizeof(SampleItem) + cdr.size();
  push(SampleItem{true, t, std::move(cdr), publish_time_ns}, bytes, false);
}

void RecordingThread::command(double t, std::string cdr, std::uint64_t publish_time_ns) {
  const std::size_t bytes = sizeof(SampleItem) + cdr.size();
  push(SampleItem{false, t, std::move(cdr), publish_time_ns}, bytes, false);
}

void RecordingThread::metadata(std::string name, std::map<std::string, std::string> entries) {
  push(MetadataItem{std::move(name), std::move(entries)}, 256, true);
}

void RecordingThread::loop() {
  ::pthread_setname_np(::pthread_self(), "sextant-mcap");  // in top, perf and gdb
  std::deque<Item> taken;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    work_.wait(lock, [&] { return stopping_ || woken_; });
    woken_ = false;
    if (queue_.empty()) {
      if (stopping_) return;  // everything written
      continue;
    }
    taken.swap(queue_);  // all of it: the callers append to an empty queue meanwhile
    const std::size_t bytes = queued_bytes_;
    lock.unlock();
    for (Item& item : taken) write(item);
    taken.clear();
    lock.lock();
    queued_bytes_ -= bytes;  // what came meanwhile stays counted
    if (callers_waiting_ > 0) room_.notify_all();
    // Take what came meanwhile at once if it is a quarter of the bound, a caller still waits,
    // or the recording ends; else wait for the next wake-up.
    if (stopping_ || callers_waiting_ > 0 || queued_bytes_ >= max_queued_bytes_ / 4) woken_ = true;
  }
}

void RecordingThread::write(Item& item) {
  if (!error_.empty()) return;  // the sink failed: later work is skipped
  try {
    std::visit(
        [this](auto& x) {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, RowItem>) {
            channels_.row(x.row, x.publish);
          } else if constexpr (std::is_same_v<T, EventItem>) {
            channels_.event(x.line, x.t, x.publish);
          } else if constexpr (std::is_same_v<T, SampleItem>) {
            if (x.sensing) {
              channels_.sensing(x.t, x.cdr, x.publish);
            } else {
              channels_.command(x.t, x.cdr, x.publish);
            }
          } else {
            channels_.metadata(x.name, x.entries);
          }
        },
        item);
  } catch (const std::exception& e) {
    error_ = e.what();  // only this thread writes it until finish() joins
  }
}

std::uint64_t RecordingThread::wake_ups() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return wake_ups_;
}

std::string RecordingThread::finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) return error_;
    finished_ = true;
    stopping_ = true;
    woken_ = true;
    work_.notify_one();
    room_.notify_all();
  }
  thread_.join();
  return error_;
}

}  // namespace sextant::record
