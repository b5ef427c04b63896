#pragma once
// The view on the recording's channel layer (sextant::record, common/record): the server as
// one more ChannelSink of a run's channels (live: RunChannels writes to it as to run.mcap),
// and a Recording over Sextant's MCAP reader (replay).

#include <memory>
#include <string>

#include "sextant/record/channels.h"
#include "sextant/record/mcap_reader.h"
#include "sextant/view/player.h"
#include "sextant/view/server.h"

namespace sextant::view {

/// A recorded channel as advertised; /status keeps the latest message of every agent.
Channel advertised_channel(const record::Channel& channel);

/// The server as a sink of a run's channels: add_channel advertises, write publishes (the
/// publish time is not part of the protocol's message data).
class ServerSink : public record::ChannelSink {
 public:
  explicit ServerSink(ViewServer& server) : server_(server) {}
  record::ChannelId add_channel(const record::Channel& channel) override;
  void write(record::ChannelId channel, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
             std::string_view data) override;

 private:
  ViewServer& server_;
  std::map<record::ChannelId, std::uint32_t> ids_;
};

/// A run.mcap as the player reads it: every read goes through the file's chunk and message
/// indexes (McapReader::read), a seek reads the chunks before t that hold what is missing.
class McapRecording : public Recording {
 public:
  explicit McapRecording(const std::string& path);
  std::vector<Channel> channels() const override;
  std::uint64_t start_ns() const override { return reader_.start_time(); }
  std::uint64_t end_ns() const override { return reader_.end_time(); }
  std::unique_ptr<Cursor> messages_after(std::optional<std::uint64_t> after_ns) override;
  std::vector<RecordedMessage> latest_at(std::uint64_t t_ns) override;
  const record::McapReader& reader() const { return reader_; }

 private:
  record::McapReader reader_;
  int agents_ = 0;  // from the "sextant.run" metadata: how many /status keys to find
};

}  // namespace sextant::view
