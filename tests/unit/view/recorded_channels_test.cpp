// The replay's reading of a run.mcap (McapRecording over record::McapReader): a file written by
// the recording's own writer (record::McapWriter through record::RunChannels) is read back in
// log-time order chunk span by chunk span, and the state at any t (latest_at) is exactly the
// messages a reader that scanned the whole file would keep, found through the chunk indexes.
#include "sextant/view/recorded_channels.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <random>

#include <unistd.h>

#include "sextant/record/mcap_writer.h"

namespace sextant::view {
namespace {

namespace fs = std::filesystem;

record::RunInfo run_of(int agents) {
  record::RunInfo run;
  run.scenario = "test";
  run.mode = "sim";
  run.law = "frameless";
  run.agents = agents;
  for (int i = 0; i + 1 < agents; ++i) run.edges.push_back({i, i + 1});
  run.target = Eigen::Matrix3Xd::Random(3, agents);
  return run;
}

record::Row row_of(long step, int agents, std::mt19937& random) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  record::Row row;
  row.step = step;
  row.t = 0.01 * static_cast<double>(step);
  row.p_W.resize(3, agents);
  row.q_W_B.resize(4, agents);
  for (int i = 0; i < agents; ++i) {
    row.p_W.col(i) << u(random), u(random), u(random);
    row.q_W_B.col(i) << 1.0, 0.0, 0.0, 0.0;
  }
  row.bearing_error = std::abs(u(random));
  row.scale = 1.0;
  return row;
}

struct Written {
  fs::path path;
  std::vector<RecordedMessage> all;  // as a full scan reads them
};

/// A run of `steps` rows with events every 37 steps (killing and restarting agents: /status),
/// in small chunks so that it has many.
Written write_run(const std::string& name, int steps, int agents) {
  Written w;
  w.path = fs::temp_directory_path() / ("sextant_view_" + name + "_" + std::to_string(::getpid()) + ".mcap");
  std::mt19937 random(7);
  {
    record::McapWriterOptions options;
    options.chunk_size = 16u << 10;
    record::McapWriter writer(w.path.string(), options);
    record::RunChannels channels(writer, run_of(agents));
    for (int k = 0; k < steps; ++k) {
      const record::Row row = row_of(k, agents, random);
      channels.row(row);
      if (k % 37 == 5) {
        const int agent = k % agents;
        channels.event({{"event", (k / 37) % 2 ? "agent_restarted" : "agent_killed"}, {"agent", agent}},
                       row.t);
      }
    }
    writer.close();
  }
  const record::McapReader reader(w.path.string());
  reader.read({}, [&](const record::McapMessage& m) {
    w.all.push_back({m.channel, m.log_time, std::string(m.data)});
    return true;
  });
  return w;
}

/// What a reader that read everything up to t keeps: per channel the messages of its greatest
/// log time <= t, and for /status the last message of every agent.
std::multiset<std::pair<std::uint32_t, std::string>> expected_state(
    const Written& w, const McapRecording& recording, std::uint64_t t) {
  record::ChannelId status = 0;
  for (const auto& [id, c] : recording.reader().channels()) {
    if (c.topic == record::kStatusTopic) status = id;
  }
  std::map<std::uint32_t, std::pair<std::uint64_t, std::vector<std::string>>> latest;
  std::map<int, std::string> by_agent;
  for (const RecordedMessage& m : w.all) {
    if (m.log_time_ns > t) break;
    if (m.channel_id == status) {
      by_agent[nlohmann::json::parse(m.payload)["agent"].get<int>()] = m.payload;
      continue;
    }
    auto& [time, payloads] = latest[m.channel_id];
    if (payloads.empty() || m.log_time_ns > time) {
      payloads.clear();
      time = m.log_time_ns;
    }
    payloads.push_back(m.payload);
  }
  std::multiset<std::pair<std::uint32_t, std::string>> out;
  for (const auto& [channel, entry] : latest) {
    for (const std::string& p : entry.second) out.insert({channel, p});
  }
  for (const auto& [agent, p] : by_agent) out.insert({status, p});
  return out;
}

TEST(McapRecording, CursorReadsEveryMessageInLogTimeOrderFromAnyTime) {
  const Written w = write_run("cursor", 900, 6);
  McapRecording recording(w.path.string());
  ASSERT_GT(recording.reader().chunks().size(), 5u);  // the spans cross chunks
  auto all = recording.messages_after(std::nullopt);
  std::size_t k = 0;
  for (auto m = all->next(); m; m = all->next(), ++k) {
    ASSERT_LT(k, w.all.size());
    EXPECT_EQ(m->log_time_ns, w.all[k].log_time_ns);
    EXPECT_EQ(m->channel_id, w.all[k].channel_id);
    ASSERT_EQ(m->payload, w.all[k].payload) << "message " << k;
  }
  EXPECT_EQ(k, w.all.size());
  for (const std::size_t at : {std::size_t{0}, w.all.size() / 3, w.all.size() - 1}) {
    const std::uint64_t t = w.all[at].log_time_ns;
    auto after = recording.messages_after(t);
    std::size_t first = 0;
    while (first < w.all.size() && w.all[first].log_time_ns <= t) ++first;
    for (std::size_t j = first; j < w.all.size(); ++j) {
      const auto m = after->next();
      ASSERT_TRUE(m.has_value()) << "after t = " << t << ": ended at " << j;
      ASSERT_EQ(m->payload, w.all[j].payload);
    }
    EXPECT_FALSE(after->next().has_value());
  }
  fs::remove(w.path);
}

TEST(McapRecording, StateAtAnyTimeIsThatOfAFullScan) {
  const Written w = write_run("state", 900, 6);
  McapRecording recording(w.path.string());
  for (const std::size_t at : {std::size_t{0}, std::size_t{17}, w.all.size() / 2, w.all.size() - 1}) {
    const std::uint64_t t = w.all[at].log_time_ns;
    std::multiset<std::pair<std::uint32_t, std::string>> got;
    for (const RecordedMessage& m : recording.latest_at(t)) {
      EXPECT_LE(m.log_time_ns, t);
      got.insert({m.channel_id, m.payload});
    }
    EXPECT_EQ(got, expected_state(w, recording, t)) << "at t = " << t << " ns";
  }
  fs::remove(w.path);
}

}  // namespace
}  // namespace sextant::view
