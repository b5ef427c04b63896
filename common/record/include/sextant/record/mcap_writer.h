#pragma once
// A small MCAP writer (mcap.dev/spec, major version 0): what Sextant's runs need and no more.
//
//   <magic><Header><Schema>...<Channel>...<Metadata>...<Chunk><Message Index>... ...<Data End>
//   <Schema>...<Channel>...<Statistics><Chunk Index>...<Metadata Index>...
//   <Summary Offset>...<Footer><magic>
//
// Schemas, channels and metadata go straight into the data section when added (so a file cut
// short still names its channels); messages go into chunks, compressed with zstd on the calling
// thread (its window over the whole chunk), each followed by one Message Index per channel it
// holds. A chunk is written (with
// write(2): in the kernel's hands, so a process killed afterwards keeps it) once it holds
// `chunk_size` uncompressed bytes or its first message is `chunk_max_age_s` old. Every CRC the
// format has is filled in: each chunk's records, the data section, the summary.
//
// Not thread-safe: one thread at a time (RecordingThread is that thread in a run).

#include <chrono>
#include <cstdint>
#include <map>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "sextant/record/channels.h"

namespace sextant::record {

struct McapWriterOptions {
  std::size_t chunk_size = 4u << 20;  // uncompressed bytes of records before a chunk is written
  double chunk_max_age_s = 1.0;       // wall time from a chunk's first message to its writing
  int zstd_level = 1;                 // 0: no compression (compression "")
  std::string profile;                // MCAP Header profile (none of the well-known ones)
  std::string library = "sextant";    // Header library
  // zstd's window (log2 bytes) and match finder's hash table (log2 entries) at that level; 0:
  // the level's own (level 1 on 4 MiB: 19 and 14). The window covers a whole chunk, so that a
  // row matches all the rows before it in the chunk, not only the last one (docs/recording.md).
  int zstd_window_log = 22;
  int zstd_hash_log = 15;
};

class McapWriter : public ChannelSink {
 public:
  /// Creates (or truncates) `path` and writes the magic and the header. Throws InputError
  /// naming the file when it cannot be created.
  explicit McapWriter(const std::string& path, McapWriterOptions options = {});
  ~McapWriter() override;  // close(), errors swallowed
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  ChannelId add_channel(const Channel& channel) override;
  void write(ChannelId channel, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
             std::string_view data) override;
  void metadata(const std::string& name,
                const std::map<std::string, std::string>& entries) override;

  /// Writes the open chunk, the data end, the summary and the footer: the file is complete.
  /// Once; throws std::runtime_error when the file cannot be written (then it is left as a
  /// file cut short).
  void close();

  const std::string& path() const { return path_; }
  std::uint64_t message_count() const { return message_count_; }
  std::uint64_t bytes_written() const { return offset_; }

 private:
  struct MetadataIndexRecord {
    std::uint64_t offset = 0, length = 0;
    std::string name;
  };

  void write_bytes(const std::string& bytes);  // to the file, the data CRC and the offset
  void flush_chunk();

  std::string path_;
  McapWriterOptions options_;
  int fd_ = -1;
  bool closed_ = false;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;  // running CRC-32 state of every byte written so far

  std::vector<std::string> schema_records_;   // for the summary
  std::vector<std::string> channel_records_;  // for the summary
  std::map<std::string, std::uint16_t> schema_ids_;  // by name + encoding + data
  std::uint16_t channels_ = 0;

  // The open chunk: its records, uncompressed, and per channel (log time, offset) pairs.
  std::string chunk_;
  std::map<ChannelId, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::chrono::steady_clock::time_point chunk_opened_;
  void* zstd_ = nullptr;  // ZSTD_CCtx, reused
  std::unique_ptr<char[]> compressed_;  // the compressed records of a chunk, reused
  std::size_t compressed_capacity_ = 0;

  // The Chunk Index records of the summary, written as each chunk is: to an unlinked temporary
  // file (nothing held per chunk in memory, one chunk a second of a realtime run), or, when no
  // temporary file can be made, to chunk_index_records_.
  std::FILE* chunk_index_file_ = nullptr;
  std::string chunk_index_records_;
  std::uint32_t chunk_count_ = 0;
  std::vector<MetadataIndexRecord> metadata_indexes_;
  std::map<ChannelId, std::uint64_t> channel_counts_;
  std::uint64_t message_count_ = 0;
  std::uint64_t start_time_ = 0, end_time_ = 0;
  std::vector<std::uint32_t> sequences_;  // per channel, the next Message sequence
};

}  // namespace sextant::record
