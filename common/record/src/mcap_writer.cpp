#include "sextant/record/mcap_writer.h"

#include <fcntl.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

#include "mcap_format.h"
#include "sextant/base/error.h"

namespace sextant::record {

namespace {

/// A Message record's bytes before its data: opcode, length, channel, sequence, two times.
constexpr std::size_t kMessageHeader = 1 + 8 + 2 + 4 + 8 + 8;

std::string errno_text() { return std::strerror(errno); }

}  // namespace

McapWriter::McapWriter(const std::string& path, McapWriterOptions options)
    : path_(path), options_(std::move(options)) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(path + ": cannot create: " + errno_text());
  if (options_.zstd_level > 0) {
    auto* zstd = ZSTD_createCCtx();
    zstd_ = zstd;
    if (!zstd) throw std::runtime_error(path + ": cannot make a zstd context");
    // Sticky parameters: every chunk is compressed with them (ZSTD_compress2).
    auto set = [&](ZSTD_cParameter parameter, int value) {
      const std::size_t result = ZSTD_CCtx_setParameter(zstd, parameter, value);
      if (ZSTD_isError(result)) {
        ZSTD_freeCCtx(zstd);  // the destructor does not run for a constructor that throws
        zstd_ = nullptr;
        ::close(fd_);
        fd_ = -1;
        throw std::runtime_error(path + ": zstd parameter " + std::to_string(parameter) + " = " +
                                 std::to_string(value) + ": " + ZSTD_getErrorName(result));
      }
    };
    set(ZSTD_c_compressionLevel, options_.zstd_level);
    if (options_.zstd_window_log > 0) set(ZSTD_c_windowLog, options_.zstd_window_log);
    if (options_.zstd_hash_log > 0) set(ZSTD_c_hashLog, options_.zstd_hash_log);
  }
  chunk_index_file_ = std::tmpfile();
  std::string start(mcap::kMagic, mcap::kMagicSize);
  std::string header;
  mcap::put_string(header, options_.profile);
  mcap::put_string(header, options_.library);
  mcap::put_record(start, mcap::kHeader, header);
  write_bytes(start);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (const std::exception&) {
    // The file stays cut short; a destructor has nowhere to say so.
  }
  if (zstd_) ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_));
  if (fd_ >= 0) ::close(fd_);
  if (chunk_index_file_) std::fclose(chunk_index_file_);
}

void McapWriter::write_bytes(const std::string& bytes) {
  const char* at = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t written = ::write(fd_, at, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(path_ + ": cannot write: " + errno_text());
    }
    at += written;
    left -= static_cast<std::size_t>(written);
  }
  data_crc_ = mcap::crc32(data_crc_, bytes);
  offset_ += bytes.size();
}

ChannelId McapWriter::add_channel(const Channel& channel) {
  SEXTANT_DEMAND(!closed_);  // no channel after close
  std::string records;
  std::uint16_t schema_id = 0;
  if (!channel.schema.encoding.empty() || !channel.schema.data.empty()) {
    const std::string key = channel.schema.name + '\0' + channel.schema.encoding + '\0' +
                            channel.schema.data;
    const auto it = schema_ids_.find(key);
    if (it != schema_ids_.end()) {
      schema_id = it->second;
    } else {
      schema_id = static_cast<std::uint16_t>(schema_ids_.size() + 1);  // 0 means none
      schema_ids_[key] = schema_id;
      std::string content;
      mcap::put<std::uint16_t>(content, schema_id);
      mcap::put_string(content, channel.schema.name);
      mcap::put_string(content, channel.schema.encoding);
      mcap::put_string(content, channel.schema.data);
      std::string record;
      mcap::put_record(record, mcap::kSchema, content);
      records += record;
      schema_records_.push_back(std::move(record));
    }
  }
  const ChannelId id = channels_++;
  std::string content;
  mcap::put<std::uint16_t>(content, id);
  mcap::put<std::uint16_t>(content, schema_id);
  mcap::put_string(content, channel.topic);
  mcap::put_string(content, channel.message_encoding);
  mcap::put_map(content, channel.metadata);
  std::string record;
  mcap::put_record(record, mcap::kChannel, content);
  records += record;
  channel_records_.push_back(std::move(record));
  channel_counts_[id] = 0;
  sequences_.push_back(0);
  // Into the data section at once, ahead of any chunk with its messages.
  write_bytes(records);
  return id;
}

void McapWriter::metadata(const std::string& name,
                          const std::map<std::string, std::string>& entries) {
  SEXTANT_DEMAND(!closed_);  // no metadata after close
  std::string content;
  mcap::put_string(content, name);
  mcap::put_map(content, entries);
  std::string record;
  mcap::put_record(record, mcap::kMetadata, content);
  metadata_indexes_.push_back({offset_, record.size(), name});
  write_bytes(record);
}

void McapWriter::write(ChannelId channel, std::uint64_t log_time_ns,
                       std::uint64_t publish_time_ns, std::string_view data) {
  SEXTANT_DEMAND(!closed_);             // no message after close
  SEXTANT_DEMAND(channel < channels_);  // a channel add_channel gave
  const auto now = std::chrono::steady_clock::now();
  if (chunk_.empty()) {
    chunk_opened_ = now;
    chunk_start_ = chunk_end_ = log_time_ns;
  }
  chunk_index_[channel].emplace_back(log_time_ns, chunk_.size());
  chunk_.reserve(chunk_.size() + kMessageHeader + data.size());
  mcap::put<std::uint8_t>(chunk_, mcap::kMessage);
  mcap::put<std::uint64_t>(chunk_, 2 + 4 + 8 + 8 + data.size());
  mcap::put<std::uint16_t>(chunk_, channel);
  mcap::put<std::uint32_t>(chunk_, sequences_[channel]++);
  mcap::put<std::uint64_t>(chunk_, log_time_ns);
  mcap::put<std::uint64_t>(chunk_, publish_time_ns);
  chunk_.append(data);
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  start_time_ = message_count_ == 0 ? log_time_ns : std::min(start_time_, log_time_ns);
  end_time_ = std::max(end_time_, log_time_ns);
  ++message_count_;
  ++channel_counts_[channel];
  if (chunk_.size() >= options_.chunk_size ||
      std::chrono::duration<double>(now - chunk_opened_).count() >= options_.chunk_max_age_s) {
    flush_chunk();
  }
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  std::string_view records = chunk_;
  std::string compression;
  if (zstd_) {
    const std::size_t bound = ZSTD_compressBound(chunk_.size());
    if (bound > compressed_capacity_) {
      compressed_.reset(new char[bound]);  // not zeroed: zstd writes what it uses
      compressed_capacity_ = bound;
    }
    const std::size_t size = ZSTD_compress2(static_cast<ZSTD_CCtx*>(zstd_), compressed_.get(),
                                            compressed_capacity_, chunk_.data(), chunk_.size());
    if (ZSTD_isError(size)) {
      throw std::runtime_error(path_ + ": zstd: " + ZSTD_getErrorName(size));
    }
    records = std::string_view(compressed_.get(), size);
    compression = "zstd";
  }
  std::string out;
  out.reserve(records.size() + 64 + 32 * chunk_index_.size());
  const std::uint64_t chunk_offset = offset_;
  std::string content;
  mcap::put<std::uint64_t>(content, chunk_start_);
  mcap::put<std::uint64_t>(content, chunk_end_);
  mcap::put<std::uint64_t>(content, chunk_.size());
  mcap::put<std::uint32_t>(content, mcap::crc32(0, chunk_));
  mcap::put_string(content, compression);
  mcap::put<std::uint64_t>(content, records.size());
  mcap::put<std::uint8_t>(out, mcap::kChunk);
  mcap::put<std::uint64_t>(out, content.size() + records.size());
  out += content;
  out.append(records);
  const std::uint64_t chunk_length = out.size();
  std::string index_offsets;  // of the Chunk Index: channel, Message Index offset
  // One Message Index per channel of the chunk, its entries in log-time order.
  for (auto& [channel, entries] : chunk_index_) {
    std::stable_sort(entries.begin(), entries.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    mcap::put<std::uint16_t>(index_offsets, channel);
    mcap::put<std::uint64_t>(index_offsets, offset_ + out.size());
    std::string message_index;
    mcap::put<std::uint16_t>(message_index, channel);
    mcap::put<std::uint32_t>(message_index, static_cast<std::uint32_t>(16 * entries.size()));
    for (const auto& [time, at] : entries) {
      mcap::put<std::uint64_t>(message_index, time);
      mcap::put<std::uint64_t>(message_index, at);
    }
    mcap::put_record(out, mcap::kMessageIndex, message_index);
  }
  const std::uint64_t index_length = offset_ + out.size() - (chunk_offset + chunk_length);
  write_bytes(out);  // the chunk and its indexes in one write(2)
  // Its Chunk Index record for the summary.
  std::string fields;
  mcap::put<std::uint64_t>(fields, chunk_start_);
  mcap::put<std::uint64_t>(fields, chunk_end_);
  mcap::put<std::uint64_t>(fields, chunk_offset);
  mcap::put<std::uint64_t>(fields, chunk_length);
  mcap::put<std::uint32_t>(fields, static_cast<std::uint32_t>(index_offsets.size()));
  fields += index_offsets;
  mcap::put<std::uint64_t>(fields, index_length);
  mcap::put_string(fields, compression);
  mcap::put<std::uint64_t>(fields, records.size());
  mcap::put<std::uint64_t>(fields, chunk_.size());
  std::string record;
  mcap::put_record(record, mcap::kChunkIndex, fields);
  if (!chunk_index_file_) {
    chunk_index_records_ += record;
  } else if (std::fwrite(record.data(), 1, record.size(), chunk_index_file_) != record.size()) {
    throw std::runtime_error(path_ + ": cannot keep the chunk index in a temporary file: " +
                             errno_text());
  }
  ++chunk_count_;
  chunk_.clear();
  chunk_index_.clear();
}

void McapWriter::close() {
  if (closed_) return;
  closed_ = true;
  flush_chunk();
  {
    std::string data_end;
    std::string content;
    mcap::put<std::uint32_t>(content, data_crc_);  // every byte before this record
    mcap::put_record(data_end, mcap::kDataEnd, content);
    write_bytes(data_end);
  }
  // The summary, grouped by opcode, each group's place in a Summary Offset record.
  const std::uint64_t summary_start = offset_;
  std::string summary;
  std::vector<std::tuple<std::uint8_t, std::uint64_t, std::uint64_t>> groups;
  auto group = [&](std::uint8_t opcode, const std::string& records) {
    if (records.empty()) return;
    groups.emplace_back(opcode, summary_start + summary.size(), records.size());
    summary += records;
  };
  std::string records;
  for (const std::string& r : schema_records_) records += r;
  group(mcap::kSchema, records);
  records.clear();
  for (const std::string& r : channel_records_) records += r;
  group(mcap::kChannel, records);
  {
    std::string content;
    mcap::put<std::uint64_t>(content, message_count_);
    mcap::put<std::uint16_t>(content, static_cast<std::uint16_t>(schema_records_.size()));
    mcap::put<std::uint32_t>(content, channels_);
    mcap::put<std::uint32_t>(content, 0);  // attachments
    mcap::put<std::uint32_t>(content, static_cast<std::uint32_t>(metadata_indexes_.size()));
    mcap::put<std::uint32_t>(content, chunk_count_);
    mcap::put<std::uint64_t>(content, start_time_);
    mcap::put<std::uint64_t>(content, end_time_);
    std::string counts;
    for (const auto& [channel, count] : channel_counts_) {
      mcap::put<std::uint16_t>(counts, channel);
      mcap::put<std::uint64_t>(counts, count);
    }
    mcap::put<std::uint32_t>(content, static_cast<std::uint32_t>(counts.size()));
    content += counts;
    records.clear();
    mcap::put_record(records, mcap::kStatistics, content);
    group(mcap::kStatistics, records);
  }
  records = chunk_index_records_;
  if (chunk_index_file_) {
    std::rewind(chunk_index_file_);
    char block[1 << 16];
    std::size_t got = 0;
    while ((got = std::fread(block, 1, sizeof block, chunk_index_file_)) > 0) records.append(block, got);
    if (std::ferror(chunk_index_file_)) {
      throw std::runtime_error(path_ + ": cannot read the chunk index back: " + errno_text());
    }
  }
  group(mcap::kChunkIndex, records);
  records.clear();
  for (const MetadataIndexRecord& m : metadata_indexes_) {
    std::string content;
    mcap::put<std::uint64_t>(content, m.offset);
    mcap::put<std::uint64_t>(content, m.length);
    mcap::put_string(content, m.name);
    mcap::put_record(records, mcap::kMetadataIndex, content);
  }
  group(mcap::kMetadataIndex, records);

  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& [opcode, start, length] : groups) {
    std::string content;
    mcap::put<std::uint8_t>(content, opcode);
    mcap::put<std::uint64_t>(content, start);
    mcap::put<std::uint64_t>(content, length);
    mcap::put_record(summary, mcap::kSummaryOffset, content);
  }
  // The footer; its CRC covers the summary up to and including summary_offset_start.
  mcap::put<std::uint8_t>(summary, mcap::kFooter);
  mcap::put<std::uint64_t>(summary, 8 + 8 + 4);
  mcap::put<std::uint64_t>(summary, summary_start);
  mcap::put<std::uint64_t>(summary, summary_offset_start);
  mcap::put<std::uint32_t>(summary, mcap::crc32(0, summary));
  summary.append(mcap::kMagic, mcap::kMagicSize);
  write_bytes(summary);
}

}  // namespace sextant::record
