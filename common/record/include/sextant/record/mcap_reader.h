#pragma once
// A reader of Sextant's own MCAP files (mcap_writer.h; chunks uncompressed or zstd): what
// `sextant plot` and `sextant view` need to replay a run.
//
// A complete file is opened through its footer and summary (schemas, channels, statistics,
// chunk indexes, metadata indexes); reading a time range then decompresses only the chunks
// that overlap it and finds the messages through each chunk's message indexes. A file cut
// short (a world killed mid-run) has no footer: it is scanned from the start instead and
// every complete chunk whose CRC holds is kept (complete() false, the tail lost).
// Every CRC present is checked: chunks when read, the summary and the data section on open.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "sextant/record/channels.h"

namespace sextant::record {

/// One message as read: `data` is valid during the visitor's call only.
struct McapMessage {
  ChannelId channel = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  std::string_view data;
};

struct McapChunkInfo {
  std::uint64_t start = 0, end = 0;    // log times of its first and last message
  std::uint64_t offset = 0, length = 0;  // of the Chunk record in the file
  std::map<ChannelId, std::uint64_t> index_offsets;  // Message Index record per channel
  std::string compression;
  std::uint64_t compressed = 0, uncompressed = 0;
};

struct McapReadOptions {
  std::uint64_t start = 0;                     // log times, inclusive
  std::uint64_t end = UINT64_MAX;
  std::set<std::string> topics;                // none: every channel
};

class McapReader {
 public:
  /// Opens and indexes `path`. Throws InputError naming the file when it is not an MCAP file
  /// (bad magic, a record that does not parse, a CRC that does not hold in a complete file).
  explicit McapReader(const std::string& path);

  /// Whether the file has its footer and summary; false: cut short, recovered by a scan.
  bool complete() const { return complete_; }
  const std::string& path() const { return path_; }
  const std::map<ChannelId, Channel>& channels() const { return channels_; }
  /// The id of a topic's channel, if the file has it.
  std::optional<ChannelId> channel(const std::string& topic) const;
  const std::vector<McapChunkInfo>& chunks() const { return chunks_; }
  /// Messages per channel (the statistics of a complete file; counted by the scan otherwise).
  const std::map<ChannelId, std::uint64_t>& message_counts() const { return counts_; }
  std::uint64_t message_count() const;
  std::uint64_t start_time() const { return start_time_; }
  std::uint64_t end_time() const { return end_time_; }
  /// The entries of the metadata record `name` (empty when there is none).
  std::map<std::string, std::string> metadata(const std::string& name) const;

  /// Visits the messages of `options` in log-time order (ties: file order), reading only the
  /// chunks that overlap [start, end] and, in each, only the messages its message indexes place
  /// in the range. The visitor returns false to stop. Throws InputError when a chunk's CRC
  /// does not hold or its data do not parse.
  void read(const McapReadOptions& options,
            const std::function<bool(const McapMessage&)>& visit) const;

 private:
  void open_summary(std::uint64_t summary_start, std::uint64_t summary_offset_start);
  void scan();
  std::string read_at(std::uint64_t offset, std::uint64_t length) const;
  std::string chunk_records(const McapChunkInfo& chunk) const;  // decompressed, CRC checked

  std::string path_;
  std::uint64_t size_ = 0;
  bool complete_ = false;
  std::map<ChannelId, Channel> channels_;
  std::map<std::uint16_t, Schema> schemas_;
  std::vector<McapChunkInfo> chunks_;
  std::map<ChannelId, std::uint64_t> counts_;
  std::uint64_t start_time_ = 0, end_time_ = 0;
  std::map<std::string, std::uint64_t> metadata_offsets_;  // name -> record offset
  std::map<std::string, std::map<std::string, std::string>> scanned_metadata_;
};

}  // namespace sextant::record
