// The channel layer: numbers read back to the same double (shortest round-trip), log times,
// the messages of a row as their schemas name them, the agents' status from the events, and
// the channels RunChannels adds to a sink (the /dds ones only for a run with the exchange).
#include "sextant/record/channels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

namespace sextant::record {
namespace {

using nlohmann::json;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

Row row_of(int n, std::mt19937_64& rng) {
  Row row;
  row.step = 7;
  row.t = 7 * 0.01;
  std::normal_distribution<double> normal;
  row.p_W = Eigen::Matrix3Xd::NullaryExpr(3, n, [&] { return normal(rng); });
  row.q_W_B.resize(4, n);
  for (int i = 0; i < n; ++i) row.q_W_B.col(i) = Eigen::Vector4d::NullaryExpr([&] { return normal(rng); }).normalized();
  row.bearing_error = std::abs(normal(rng));
  row.sync_error = 1e-300 * std::abs(normal(rng));  // tiny and denormal-near
  row.centroid_drift = 5e-324;                        // the smallest denormal
  row.scale_drift = -0.0;
  row.min_distance = 1.7976931348623157e308;
  row.centroid_W = row.p_W.rowwise().mean();
  row.scale = 1.3;
  return row;
}

RunInfo run_of(int n, const std::string& law, bool dds = false) {
  RunInfo run;
  run.scenario = "test";
  run.mode = "sim";
  run.law = law;
  run.dimension = 3;
  run.agents = n;
  run.dt = 0.01;
  run.steps = 100;
  for (int i = 0; i + 1 < n; ++i) run.edges.push_back({i, i + 1});
  run.target = Eigen::Matrix3Xd::Random(3, n);
  run.dds = dds;
  return run;
}

TEST(Unit, ChannelsNumbersReadBackToTheSameDouble) {
  std::mt19937_64 rng(16);
  const Row row = row_of(5, rng);
  std::string text;
  encode_errors(row, text);
  const json e = json::parse(text);
  EXPECT_TRUE(same_bits(e["t"].get<double>(), row.t));
  EXPECT_TRUE(same_bits(e["bearing_error"].get<double>(), row.bearing_error));
  EXPECT_TRUE(same_bits(e["sync_error"].get<double>(), row.sync_error));
  EXPECT_TRUE(same_bits(e["centroid_drift"].get<double>(), row.centroid_drift));
  EXPECT_TRUE(same_bits(e["scale_drift"].get<double>(), row.scale_drift));  // -0 stays -0
  EXPECT_TRUE(same_bits(e["min_distance"].get<double>(), row.min_distance));
  EXPECT_EQ(e["step"], 7);
  EXPECT_EQ(e["timestamp"]["sec"], 0);
  EXPECT_EQ(e["timestamp"]["nsec"], 70000000);
  // Random doubles of every magnitude, through the poses of /agents.
  for (int trial = 0; trial < 200; ++trial) {
    Row r = row_of(3, rng);
    for (int k = 0; k < 9; ++k) {
      std::uint64_t bits = rng();
      double x;
      std::memcpy(&x, &bits, sizeof x);
      if (!std::isfinite(x)) x = 0.5;
      r.p_W(k % 3, k / 3) = x;
    }
    encode_agents(r, text);
    const json a = json::parse(text);
    for (int i = 0; i < 3; ++i) {
      const json& p = a["poses"][i]["position"];
      ASSERT_TRUE(same_bits(p["x"].get<double>(), r.p_W(0, i)));
      ASSERT_TRUE(same_bits(p["y"].get<double>(), r.p_W(1, i)));
      ASSERT_TRUE(same_bits(p["z"].get<double>(), r.p_W(2, i)));
      const json& q = a["poses"][i]["orientation"];  // Foxglove's (x, y, z, w)
      ASSERT_TRUE(same_bits(q["w"].get<double>(), r.q_W_B(0, i)));
      ASSERT_TRUE(same_bits(q["x"].get<double>(), r.q_W_B(1, i)));
      ASSERT_TRUE(same_bits(q["z"].get<double>(), r.q_W_B(3, i)));
    }
  }
  // JSON has no NaN: null.
  Row r = row;
  r.bearing_error = std::numeric_limits<double>::quiet_NaN();
  encode_errors(r, text);
  EXPECT_TRUE(json::parse(text)["bearing_error"].is_null());
}

TEST(Unit, ChannelsLogTimesAreNanoseconds) {
  EXPECT_EQ(log_time_ns(0.0), 0u);
  EXPECT_EQ(log_time_ns(-1.0), 0u);
  EXPECT_EQ(log_time_ns(std::nan("")), 0u);
  EXPECT_EQ(log_time_ns(0.07000000000000001), 70000000u);
  EXPECT_EQ(log_time_ns(30.0), 30000000000u);
  EXPECT_EQ(log_time_ns(1e300), std::numeric_limits<std::uint64_t>::max());
  EXPECT_GT(wall_clock_ns(), 1577836800000000000u);  // after 2020
}

TEST(Unit, ChannelsFormationShowsAgentsEdgesAndTheTarget) {
  std::mt19937_64 rng(17);
  const Row row = row_of(4, rng);
  for (const std::string law : {"frameless", "global"}) {
    const RunInfo run = run_of(4, law);
    std::string text;
    encode_formation(run, row, text);
    const json f = json::parse(text);
    ASSERT_EQ(f["entities"].size(), 3u);
    const json& agents = f["entities"][0];
    EXPECT_EQ(agents["id"], "agents");
    EXPECT_EQ(agents["frame_id"], "world");
    ASSERT_EQ(agents["spheres"].size(), 4u);
    // Body axes under law (19) only, each in the agent's pose.
    EXPECT_EQ(agents["lines"].size(), law == "frameless" ? 4u : 0u);
    std::string poses;
    encode_agents(row, poses);
    const json a = json::parse(poses);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(agents["spheres"][i]["pose"]["position"], a["poses"][i]["position"]);
      if (law == "frameless") {
        EXPECT_EQ(agents["lines"][i]["pose"], a["poses"][i]);
      }
    }
    const json& edges = f["entities"][1]["lines"][0];
    EXPECT_EQ(edges["indices"], json({0, 1, 1, 2, 2, 3}));
    EXPECT_EQ(edges["points"][2], a["poses"][2]["position"]);
    // The ghost: the target at the row's centroid (its pose) and scale (to three digits),
    // turned by the agents' mean attitude under law (19).
    const json& ghost = f["entities"][2]["lines"][0];
    EXPECT_LT(ghost["color"]["a"].get<double>(), 1.0);
    const json& at = ghost["pose"]["position"];
    EXPECT_EQ(Eigen::Vector3d(at["x"], at["y"], at["z"]), row.centroid_W);
    const json& turn = ghost["pose"]["orientation"];
    EXPECT_EQ(law == "global", turn == json({{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}));
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d p(ghost["points"][i]["x"], ghost["points"][i]["y"], ghost["points"][i]["z"]);
      EXPECT_NEAR((p - 1.3 * run.target.col(i)).norm(), 0.0, 1e-5 * (1 + p.norm()));
    }
  }
}

TEST(Unit, ChannelsLogCarriesTheEventsLineAndItsLevel) {
  std::string text;
  const json line = {{"event", "agent_lost"}, {"agent", 2}, {"reason", "liveliness"}, {"t", 1.5}};
  encode_log(line, 1.5, text);
  const json log = json::parse(text);
  EXPECT_EQ(log["message"], line.dump());
  EXPECT_EQ(log["name"], "agent_lost");
  EXPECT_EQ(log["level"], 4);
  EXPECT_EQ(log["timestamp"]["sec"], 1);
  EXPECT_EQ(log["timestamp"]["nsec"], 500000000);
  EXPECT_EQ(log_level({{"event", "fault_start"}}), 3);
  EXPECT_EQ(log_level({{"event", "all_matched"}}), 2);
  // Quotes, backslashes and control characters survive as JSON.
  const json odd = {{"event", "x"}, {"text", "a \"quoted\" \\ line\nnext\x01"}};
  encode_log(odd, 0.0, text);
  EXPECT_EQ(json::parse(json::parse(text)["message"].get<std::string>()), odd);
}

std::vector<std::string> lives(const std::vector<AgentStatus>& statuses) {
  std::vector<std::string> out;
  for (const AgentStatus& s : statuses) {
    out.push_back(std::to_string(s.agent) + ":" + agent_life_name(s.life) + ":" +
                  std::to_string(s.late) + "/" + std::to_string(s.stale) + "/" +
                  std::to_string(s.missing));
  }
  return out;
}

TEST(Unit, ChannelsStatusFollowsTheEvents) {
  StatusTracker tracker(3);
  // Before the clock starts: folded into the start.
  EXPECT_TRUE(tracker.event({{"event", "start_timeout"}, {"missing", "1, 2"}}).empty());
  EXPECT_EQ(lives(tracker.start()),
            (std::vector<std::string>{"0:ready:0/0/0", "1:starting:0/0/0", "2:starting:0/0/0"}));
  EXPECT_TRUE(tracker.start().empty());  // once
  EXPECT_EQ(lives(tracker.event({{"event", "agent_killed"}, {"agent", 0}})),
            (std::vector<std::string>{"0:lost:0/0/0"}));
  // Lost already: the liveliness loss that follows a kill changes nothing.
  EXPECT_TRUE(tracker.event({{"event", "agent_lost"}, {"agent", 0}, {"reason", "liveliness"}}).empty());
  EXPECT_EQ(lives(tracker.event({{"event", "agent_restarted"}, {"agent", 0}})),
            (std::vector<std::string>{"0:back:0/0/0"}));
  EXPECT_EQ(lives(tracker.event({{"event", "fault_start"}, {"kind", "freeze"}, {"agent", 0}})),
            (std::vector<std::string>{"0:frozen:0/0/0"}));
  EXPECT_EQ(lives(tracker.event({{"event", "fault_end"}, {"kind", "freeze"}, {"agent", 0}})),
            (std::vector<std::string>{"0:back:0/0/0"}));
  EXPECT_EQ(lives(tracker.event({{"event", "deadline_missed"}, {"agent", 0}, {"step", 3}})),
            (std::vector<std::string>{"0:back:0/0/1"}));
  EXPECT_EQ(lives(tracker.event({{"event", "commands_late"}, {"agent", 1}, {"late", 4u}, {"stale", 1u}})),
            (std::vector<std::string>{"1:starting:4/1/0"}));
  // A drop fault of every agent names none; an unknown agent or event changes nothing.
  EXPECT_TRUE(tracker.event({{"event", "fault_start"}, {"kind", "drop"}}).empty());
  EXPECT_TRUE(tracker.event({{"event", "agent_killed"}, {"agent", 9}}).empty());
  EXPECT_TRUE(tracker.event({{"event", "something_else"}, {"agent", 1}}).empty());
  EXPECT_TRUE(tracker.event(json::array()).empty());
  // The totals at the end set the counts (missing: answers missing and deadlines missed).
  const json totals = {{"event", "command_totals"},
                       {"agents", {{{"agent", 0}, {"late", 0u}, {"stale", 0u}, {"missing", 2u}, {"deadline_missed", 1u}},
                                   {{"agent", 1}, {"late", 4u}, {"stale", 1u}, {"missing", 0u}, {"deadline_missed", 0u}}}}};
  EXPECT_EQ(lives(tracker.event(totals)), (std::vector<std::string>{"0:back:0/0/3"}));
}

class RecordingSink : public ChannelSink {
 public:
  ChannelId add_channel(const Channel& channel) override {
    channels.push_back(channel);
    return static_cast<ChannelId>(channels.size() - 1);
  }
  void write(ChannelId channel, std::uint64_t log, std::uint64_t publish,
             std::string_view data) override {
    messages.push_back({channel, log, publish, std::string(data)});
  }
  void metadata(const std::string& name, const std::map<std::string, std::string>& e) override {
    meta[name] = e;
  }
  struct Message {
    ChannelId channel;
    std::uint64_t log, publish;
    std::string data;
  };
  std::vector<Channel> channels;
  std::vector<Message> messages;
  std::map<std::string, std::map<std::string, std::string>> meta;
};

TEST(Unit, ChannelsRunChannelsAddTheRunsChannelsAndWriteOnThem) {
  for (const bool dds : {false, true}) {
    RecordingSink sink;
    RunChannels channels(sink, run_of(3, "frameless", dds));
    std::vector<std::string> topics;
    for (const Channel& c : sink.channels) topics.push_back(c.topic);
    std::vector<std::string> expected = {"/formation", "/agents", "/errors", "/events", "/status"};
    if (dds) expected.insert(expected.end(), {"/dds/sensing", "/dds/command"});
    EXPECT_EQ(topics, expected);
    EXPECT_EQ(sink.channels[0].schema.name, "foxglove.SceneUpdate");
    EXPECT_EQ(sink.channels[1].schema.name, "foxglove.PosesInFrame");
    EXPECT_EQ(sink.channels[3].schema.name, "foxglove.Log");
    for (std::size_t k = 0; k < 5; ++k) {
      EXPECT_EQ(sink.channels[k].message_encoding, "json");
      EXPECT_EQ(sink.channels[k].schema.encoding, "jsonschema");
      EXPECT_NO_THROW(json::parse(sink.channels[k].schema.data));
    }
    if (dds) {
      EXPECT_EQ(sink.channels[5].schema.name, "sextant::msg::Sensing");
      EXPECT_EQ(sink.channels[5].schema.encoding, "omgidl");
      EXPECT_EQ(sink.channels[5].message_encoding, "cdr");
      EXPECT_NE(sink.channels[5].schema.data.find("struct Sensing"), std::string::npos);
      EXPECT_NE(sink.channels[6].schema.data.find("struct Command"), std::string::npos);
    }
    EXPECT_EQ(sink.meta["sextant.run"]["edges"], "[[0,1],[1,2]]");
    EXPECT_EQ(sink.meta["sextant.run"]["law"], "frameless");

    std::mt19937_64 rng(18);
    Row row = row_of(3, rng);
    row.t = 0.0;
    channels.event({{"event", "start"}, {"t", 0.0}}, 0.0);
    channels.row(row);           // /formation, /agents, /errors, then /status of each agent
    channels.row(row, 123456);   // the publish time given (run)
    ASSERT_EQ(sink.messages.size(), 1u + 3u + 3u + 3u);
    EXPECT_EQ(sink.messages[0].channel, channels.channel("/events").value());
    EXPECT_EQ(sink.messages[4].channel, channels.channel("/status").value());
    EXPECT_EQ(sink.messages[1].publish, sink.messages[1].log);  // sim: the log time
    EXPECT_EQ(sink.messages[7].publish, 123456u);
    if (dds) {
      channels.sensing(0.5, std::string("\0\1\0\0abc", 7));
      EXPECT_EQ(sink.messages.back().data.size(), 7u);
      EXPECT_EQ(sink.messages.back().log, 500000000u);
    } else {
      EXPECT_FALSE(channels.channel("/dds/sensing"));
      // A programming error, as every misuse of an API in Sextant (SEXTANT_DEMAND).
      EXPECT_DEATH(channels.sensing(0.5, "x"), "internal error: run_.dds failed");
    }
  }
}

}  // namespace
}  // namespace sextant::record
