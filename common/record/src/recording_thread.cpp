#include "sextant/record/recording_thread.h"

#include <exception>

namespace sextant::record {

RecordingThread::RecordingThread(ChannelSink& sink, RunInfo run, std::size_t max_queued_bytes)
    : channels_(sink, std::move(run)),
      max_queued_bytes_(max_queued_bytes),
      thread_([this] { loop(); }) {}

RecordingThread::~RecordingThread() { finish(); }

void RecordingThread::push(Item item, std::size_t bytes) {
  std::unique_lock<std::mutex> lock(mutex_);
  // Wait while the thread is behind by more than the bound (one item always passes).
  changed_.wait(lock, [&] {
    return stopping_ || queue_.empty() || queued_bytes_ + bytes <= max_queued_bytes_;
  });
  if (stopping_) return;  // finished: nothing more is recorded
  queued_bytes_ += bytes;
  queue_.emplace_back(std::move(item), bytes);
  changed_.notify_all();
}

void RecordingThread::row(Row row, std::uint64_t publish_time_ns) {
  const std::size_t bytes = sizeof(Row) + 7 * sizeof(double) * static_cast<std::size_t>(row.p_W.cols());
  push(RowItem{std::move(row), publish_time_ns}, bytes);
}

void RecordingThread::event(nlohmann::json line, double t, std::uint64_t publish_time_ns) {
  push(EventItem{std::move(line), t, publish_time_ns}, 256);
}

void RecordingThread::sensing(double t, std::string cdr, std::uint64_t publish_time_ns) {
  const std::size_t bytes = sizeof(SampleItem) + cdr.size();
  push(SampleItem{true, t, std::move(cdr), publish_time_ns}, bytes);
}

void RecordingThread::command(double t, std::string cdr, std::uint64_t publish_time_ns) {
  const std::size_t bytes = sizeof(SampleItem) + cdr.size();
  push(SampleItem{false, t, std::move(cdr), publish_time_ns}, bytes);
}

void RecordingThread::metadata(std::string name, std::map<std::string, std::string> entries) {
  push(MetadataItem{std::move(name), std::move(entries)}, 256);
}

void RecordingThread::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, and everything written
    auto [item, bytes] = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    if (error_.empty()) {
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
    lock.lock();
    queued_bytes_ -= bytes;
    changed_.notify_all();
  }
}

std::string RecordingThread::finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) return error_;
    finished_ = true;
    stopping_ = true;
    changed_.notify_all();
  }
  thread_.join();
  return error_;
}

}  // namespace sextant::record
