// RecordingThread: what several threads record reaches the sink in the order of the calls,
// nothing is dropped when the sink is slower than the callers (they wait), and an error of the
// sink ends the recording and is reported by finish().
#include "sextant/record/recording_thread.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace sextant::record {
namespace {

class SlowSink : public ChannelSink {
 public:
  explicit SlowSink(std::chrono::microseconds delay, int fail_after = -1)
      : delay_(delay), fail_after_(fail_after) {}
  ChannelId add_channel(const Channel& channel) override {
    topics.push_back(channel.topic);
    return static_cast<ChannelId>(topics.size() - 1);
  }
  void write(ChannelId channel, std::uint64_t log, std::uint64_t, std::string_view data) override {
    if (fail_after_ >= 0 && static_cast<int>(written.size()) >= fail_after_) {
      throw std::runtime_error("disk full");
    }
    std::this_thread::sleep_for(delay_);
    written.emplace_back(topics[channel], log, std::string(data));
  }
  std::vector<std::string> topics;
  std::vector<std::tuple<std::string, std::uint64_t, std::string>> written;

 private:
  std::chrono::microseconds delay_;
  int fail_after_;
};

RunInfo small_run(bool dds) {
  RunInfo run;
  run.law = "global";
  run.agents = 2;
  run.target = Eigen::Matrix3Xd::Zero(3, 2);
  run.dds = dds;
  return run;
}

TEST(Unit, RecordingThreadKeepsTheOrderAndDropsNothing) {
  SlowSink sink(std::chrono::microseconds(50));
  // A queue bound far below what is recorded: the callers wait for the thread.
  RecordingThread thread(sink, small_run(true), 2000);
  std::atomic<bool> go{false};
  auto commands = [&] {
    while (!go) std::this_thread::yield();
    for (int k = 0; k < 300; ++k) thread.command(k * 0.01, "command " + std::to_string(k));
  };
  std::thread other(commands);
  go = true;
  for (int k = 0; k < 300; ++k) thread.sensing(k * 0.01, "sensing " + std::to_string(k));
  other.join();
  EXPECT_EQ(thread.finish(), "");
  EXPECT_EQ(thread.finish(), "");  // once
  // Each thread's samples in its own order, all of them.
  int sensing = 0, command = 0;
  for (const auto& [topic, log, data] : sink.written) {
    if (topic == kSensingTopic) {
      EXPECT_EQ(data, "sensing " + std::to_string(sensing++));
    } else if (topic == kCommandTopic) {
      EXPECT_EQ(data, "command " + std::to_string(command++));
    }
  }
  EXPECT_EQ(sensing, 300);
  EXPECT_EQ(command, 300);
  thread.sensing(9.0, "after finish");  // ignored, never blocks
  EXPECT_EQ(sink.written.size(), 600u);
}

// The callers wake the thread once per row, not once per DDS sample: a step of 256 agents
// (512 samples) costs the world's threads one wake-up of the recording thread.
TEST(Unit, RecordingThreadWakesForRowsNotForEverySample) {
  SlowSink sink(std::chrono::microseconds(0));
  RecordingThread thread(sink, small_run(true), 1 << 20);
  Row row;
  row.p_W = Eigen::Matrix3Xd::Zero(3, 2);
  row.p_W(0, 1) = 1.0;
  row.q_W_B = Eigen::Matrix4Xd::Zero(4, 2);
  row.q_W_B.row(0).setOnes();
  row.scale = 1.0;
  for (int step = 0; step < 3; ++step) {
    const std::uint64_t before = thread.wake_ups();
    for (int k = 0; k < 500; ++k) {
      thread.sensing(step * 0.01, "sensing " + std::to_string(k));
      thread.command(step * 0.01, "command " + std::to_string(k));
    }
    EXPECT_EQ(thread.wake_ups(), before);  // the samples only joined the queue
    row.step = step;
    row.t = step * 0.01;
    thread.row(row);
    // The row woke the thread (unless the last row's wake-up is still pending), which takes
    // the step's 1000 samples and the row at once.
    EXPECT_LE(thread.wake_ups(), before + 1);
    if (step == 0) {
      EXPECT_EQ(thread.wake_ups(), 1u);
    }
  }
  EXPECT_EQ(thread.finish(), "");
  // Everything written, in order: 1000 samples then the row's /agents, /formation, /errors
  // (and /status once, at the first row).
  ASSERT_EQ(sink.written.size(), 3u * (1000 + 3) + 2);
  EXPECT_EQ(std::get<0>(sink.written[0]), kSensingTopic);
  EXPECT_EQ(std::get<0>(sink.written[1000]), kAgentsTopic);
}

TEST(Unit, RecordingThreadReportsTheSinksError) {
  SlowSink sink(std::chrono::microseconds(0), 5);
  RecordingThread thread(sink, small_run(false), 1 << 20);
  for (int k = 0; k < 50; ++k) thread.event({{"event", "e"}, {"k", k}}, 0.0);
  EXPECT_EQ(thread.finish(), "disk full");
  EXPECT_EQ(sink.written.size(), 5u);
}

}  // namespace
}  // namespace sextant::record
