#include "sextant/view/recorded_channels.h"

#include <algorithm>
#include <deque>
#include <set>

namespace sextant::view {

Channel advertised_channel(const record::Channel& channel) {
  Channel c;
  c.topic = channel.topic;
  c.encoding = channel.message_encoding;
  c.schema_name = channel.schema.name;
  c.schema = channel.schema.data;
  c.schema_encoding = channel.schema.encoding;
  if (channel.topic == record::kStatusTopic) c.latest_key = "agent";
  return c;
}

record::ChannelId ServerSink::add_channel(const record::Channel& channel) {
  const auto id = static_cast<record::ChannelId>(ids_.size());
  ids_[id] = server_.add_channel(advertised_channel(channel));
  return id;
}

void ServerSink::write(record::ChannelId channel, std::uint64_t log_time_ns, std::uint64_t,
                       std::string_view data) {
  server_.publish(ids_.at(channel), log_time_ns, std::string(data));
}

namespace {

/// The messages after a time, read chunk span by chunk span through the reader's indexes.
class ChunkCursor : public Recording::Cursor {
 public:
  ChunkCursor(const record::McapReader& reader, std::optional<std::uint64_t> after)
      : reader_(reader), from_(after ? *after + 1 : 0), done_(after && *after == UINT64_MAX) {}

  std::optional<RecordedMessage> next() override {
    while (queue_.empty() && !done_) fill();
    if (queue_.empty()) return std::nullopt;
    RecordedMessage m = std::move(queue_.front());
    queue_.pop_front();
    return m;
  }

 private:
  void fill() {
    // Up to the end of the first chunk that reaches past `from_` (all chunks overlapping that
    // span are read, so messages of one time split over two chunks all come).
    std::uint64_t to = UINT64_MAX;
    bool any = false;
    for (const record::McapChunkInfo& chunk : reader_.chunks()) {
      if (chunk.end >= from_) {
        to = any ? std::min(to, chunk.end) : chunk.end;
        any = true;
      }
    }
    if (!any) {
      done_ = true;
      return;
    }
    record::McapReadOptions options;
    options.start = from_;
    options.end = to;
    reader_.read(options, [&](const record::McapMessage& m) {
      queue_.push_back({m.channel, m.log_time, std::string(m.data)});
      return true;
    });
    if (to == UINT64_MAX) {
      done_ = true;
    } else {
      from_ = to + 1;
    }
  }

  const record::McapReader& reader_;
  std::uint64_t from_;
  bool done_;
  std::deque<RecordedMessage> queue_;
};

}  // namespace

McapRecording::McapRecording(const std::string& path) : reader_(path) {
  const auto run = reader_.metadata("sextant.run");
  if (const auto it = run.find("agents"); it != run.end()) {
    try {
      agents_ = std::stoi(it->second);
    } catch (const std::exception&) {
      agents_ = 0;
    }
  }
}

std::vector<Channel> McapRecording::channels() const {
  std::vector<Channel> out;
  for (const auto& [id, channel] : reader_.channels()) {
    Channel c = advertised_channel(channel);
    c.id = id;
    out.push_back(std::move(c));
  }
  return out;
}

std::unique_ptr<Recording::Cursor> McapRecording::messages_after(
    std::optional<std::uint64_t> after_ns) {
  return std::make_unique<ChunkCursor>(reader_, after_ns);
}

std::vector<RecordedMessage> McapRecording::latest_at(std::uint64_t t_ns) {
  // Per channel: the messages of its greatest log time <= t; /status: per agent. Chunks are
  // read from t backwards, each only for the channels it holds that are still missing.
  struct Found {
    std::uint64_t time = 0;
    std::vector<RecordedMessage> messages;
  };
  std::map<record::ChannelId, Found> found;
  std::map<record::ChannelId, std::map<int, RecordedMessage>> by_agent;
  std::set<record::ChannelId> missing;
  std::optional<record::ChannelId> status;
  for (const auto& [id, channel] : reader_.channels()) {
    missing.insert(id);
    if (channel.topic == record::kStatusTopic) status = id;
  }
  std::vector<const record::McapChunkInfo*> chunks;
  for (const record::McapChunkInfo& chunk : reader_.chunks()) {
    if (chunk.start <= t_ns) chunks.push_back(&chunk);
  }
  std::sort(chunks.begin(), chunks.end(),
            [](const auto* a, const auto* b) { return a->start > b->start; });
  // McapReader::read takes every chunk overlapping a range, so neighbouring chunks' reads
  // overlap where they share a time: a message is kept once (channel, sequence).
  std::set<std::pair<record::ChannelId, std::uint32_t>> taken;
  for (const record::McapChunkInfo* chunk : chunks) {
    if (missing.empty()) break;
    const std::uint64_t end = std::min(chunk->end, t_ns);
    std::set<std::string> topics;
    for (const auto& [id, offset] : chunk->index_offsets) {
      if (missing.count(id) > 0) topics.insert(reader_.channels().at(id).topic);
    }
    if (topics.empty()) continue;
    record::McapReadOptions options;
    options.start = chunk->start;
    options.end = end;
    options.topics = topics;
    std::set<record::ChannelId> seen;
    reader_.read(options, [&](const record::McapMessage& m) {
      if (missing.count(m.channel) == 0 || !taken.insert({m.channel, m.sequence}).second) {
        return true;
      }
      seen.insert(m.channel);
      if (status && m.channel == *status) {
        int agent = -1;
        try {
          agent = nlohmann::json::parse(m.data).value("agent", -1);
        } catch (const nlohmann::json::exception&) {
        }
        auto& agents = by_agent[m.channel];
        if (agents.count(agent) == 0 || agents[agent].log_time_ns <= m.log_time) {
          agents[agent] = {m.channel, m.log_time, std::string(m.data)};
        }
        return true;
      }
      Found& f = found[m.channel];
      if (f.messages.empty() || m.log_time > f.time) {
        f.messages.clear();
        f.time = m.log_time;
      }
      if (m.log_time == f.time) f.messages.push_back({m.channel, m.log_time, std::string(m.data)});
      return true;
    });
    // A channel seen here has its latest time here (later chunks were read before), complete
    // unless that time is the chunk's start, whose messages may begin in the chunk before;
    // /status until every agent's latest was seen.
    for (const record::ChannelId id : seen) {
      if (status && id == *status) {
        if (agents_ > 0 && static_cast<int>(by_agent[id].size()) >= agents_) missing.erase(id);
        continue;
      }
      if (found[id].time > chunk->start) missing.erase(id);
    }
  }
  std::vector<RecordedMessage> out;
  for (auto& [id, f] : found) {
    for (RecordedMessage& m : f.messages) out.push_back(std::move(m));
  }
  for (auto& [id, agents] : by_agent) {
    for (auto& [agent, m] : agents) out.push_back(std::move(m));
  }
  std::stable_sort(out.begin(), out.end(), [](const RecordedMessage& a, const RecordedMessage& b) {
    return a.log_time_ns < b.log_time_ns;
  });
  return out;
}

}  // namespace sextant::view
