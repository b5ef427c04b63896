#include "sextant/record/mcap_reader.h"

#include <zstd.h>

#include <algorithm>
#include <fstream>
#include <memory>
#include <queue>
#include <stdexcept>

#include "mcap_format.h"
#include "sextant/base/error.h"

namespace sextant::record {

namespace {

using mcap::Cursor;

Schema parse_schema(Cursor& c, std::uint16_t& id) {
  id = c.get<std::uint16_t>();
  Schema schema;
  schema.name = c.string();
  schema.encoding = c.string();
  schema.data = c.string();
  return schema;
}

Channel parse_channel(Cursor& c, ChannelId& id, std::uint16_t& schema_id) {
  id = c.get<std::uint16_t>();
  schema_id = c.get<std::uint16_t>();
  Channel channel;
  channel.topic = c.string();
  channel.message_encoding = c.string();
  channel.metadata = c.string_map();
  return channel;
}

McapMessage parse_message(std::string_view content) {
  Cursor c(content);
  McapMessage m;
  m.channel = c.get<std::uint16_t>();
  m.sequence = c.get<std::uint32_t>();
  m.log_time = c.get<std::uint64_t>();
  m.publish_time = c.get<std::uint64_t>();
  m.data = c.bytes(c.left());
  return m;
}

/// The fixed fields of a Chunk record's content and where its records start.
struct ChunkHeader {
  std::uint64_t start = 0, end = 0, uncompressed = 0;
  std::uint32_t crc = 0;
  std::string compression;
  std::string_view records;
};

ChunkHeader parse_chunk(std::string_view content) {
  Cursor c(content);
  ChunkHeader h;
  h.start = c.get<std::uint64_t>();
  h.end = c.get<std::uint64_t>();
  h.uncompressed = c.get<std::uint64_t>();
  h.crc = c.get<std::uint32_t>();
  h.compression = c.string();
  h.records = c.bytes(c.get<std::uint64_t>());
  return h;
}

/// The records of a chunk, decompressed, their CRC checked; `what` names the chunk in errors.
std::string decompress(const ChunkHeader& h, const std::string& what) {
  std::string records;
  if (h.compression.empty()) {
    records.assign(h.records);
  } else if (h.compression == "zstd") {
    records.resize(h.uncompressed);
    const std::size_t size =
        ZSTD_decompress(records.data(), records.size(), h.records.data(), h.records.size());
    if (ZSTD_isError(size) || size != h.uncompressed) {
      throw InputError(what + ": zstd data do not decompress to " +
                       std::to_string(h.uncompressed) + " bytes");
    }
  } else {
    throw InputError(what + ": compression " + h.compression + " is not supported");
  }
  if (records.size() != h.uncompressed) throw InputError(what + ": uncompressed size differs");
  if (h.crc != 0 && mcap::crc32(0, records) != h.crc) {
    throw InputError(what + ": CRC of the records does not hold");
  }
  return records;
}

/// Visits each record (opcode, content) of a sequence of records; false from `visit` stops.
template <class Visit>
void each_record(std::string_view bytes, Visit visit) {
  Cursor c(bytes);
  while (!c.done()) {
    const auto opcode = c.get<std::uint8_t>();
    const std::string_view content = c.bytes(c.get<std::uint64_t>());
    if (!visit(opcode, content)) return;
  }
}

}  // namespace

McapReader::McapReader(const std::string& path) : path_(path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path + ": cannot open");
  size_ = static_cast<std::uint64_t>(in.tellg());
  const std::string head = size_ >= mcap::kMagicSize ? read_at(0, mcap::kMagicSize) : "";
  if (head != std::string(mcap::kMagic, mcap::kMagicSize)) {
    throw InputError(path + ": not an MCAP file (no MCAP magic at the start)");
  }
  const std::uint64_t tail = mcap::kFooterRecordSize + mcap::kMagicSize;
  bool footer = false;
  std::uint64_t summary_start = 0, summary_offset_start = 0;
  std::uint32_t summary_crc = 0;
  if (size_ >= mcap::kMagicSize + tail) {
    const std::string end = read_at(size_ - tail, tail);
    if (end.substr(mcap::kFooterRecordSize) == std::string(mcap::kMagic, mcap::kMagicSize) &&
        static_cast<std::uint8_t>(end[0]) == mcap::kFooter) {
      Cursor c(std::string_view(end).substr(1));
      footer = c.get<std::uint64_t>() == 20;
      summary_start = c.get<std::uint64_t>();
      summary_offset_start = c.get<std::uint64_t>();
      summary_crc = c.get<std::uint32_t>();
    }
  }
  try {
    if (footer && summary_start > 0 && summary_start < size_ - tail) {
      if (summary_crc != 0) {
        // From the summary's start through the footer's summary_offset_start.
        const std::string covered = read_at(summary_start, size_ - summary_start - 8 - 4);
        if (mcap::crc32(0, covered) != summary_crc) {
          throw InputError(path + ": the summary's CRC does not hold");
        }
      }
      open_summary(summary_start, summary_offset_start);
      complete_ = true;
    } else {
      scan();
    }
  } catch (const std::out_of_range& e) {
    throw InputError(path + ": malformed MCAP: a " + e.what());
  }
}

std::string McapReader::read_at(std::uint64_t offset, std::uint64_t length) const {
  if (offset > size_ || length > size_ - offset) {
    throw InputError(path_ + ": a record reaches past the end of the file");
  }
  std::ifstream in(path_, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  std::string bytes(length, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(length));
  if (!in) throw InputError(path_ + ": cannot read " + std::to_string(length) + " bytes");
  return bytes;
}

void McapReader::open_summary(std::uint64_t summary_start, std::uint64_t summary_offset_start) {
  const std::uint64_t end = summary_offset_start > 0
                                ? summary_offset_start
                                : size_ - mcap::kFooterRecordSize - mcap::kMagicSize;
  if (end < summary_start) throw InputError(path_ + ": summary offsets out of order");
  const std::string summary = read_at(summary_start, end - summary_start);
  std::map<ChannelId, std::uint16_t> schema_of;
  bool statistics = false;
  each_record(summary, [&](std::uint8_t opcode, std::string_view content) {
    Cursor c(content);
    switch (opcode) {
      case mcap::kSchema: {
        std::uint16_t id = 0;
        Schema schema = parse_schema(c, id);
        schemas_[id] = std::move(schema);
        break;
      }
      case mcap::kChannel: {
        ChannelId id = 0;
        std::uint16_t schema = 0;
        Channel channel = parse_channel(c, id, schema);
        channels_[id] = std::move(channel);
        schema_of[id] = schema;
        break;
      }
      case mcap::kStatistics: {
        statistics = true;
        c.get<std::uint64_t>();  // message_count: the per-channel counts follow
        c.get<std::uint16_t>();
        c.get<std::uint32_t>();
        c.get<std::uint32_t>();
        c.get<std::uint32_t>();
        c.get<std::uint32_t>();
        start_time_ = c.get<std::uint64_t>();
        end_time_ = c.get<std::uint64_t>();
        Cursor counts(c.bytes(c.get<std::uint32_t>()));
        while (!counts.done()) {
          const auto channel = counts.get<std::uint16_t>();
          counts_[channel] = counts.get<std::uint64_t>();
        }
        break;
      }
      case mcap::kChunkIndex: {
        McapChunkInfo chunk;
        chunk.start = c.get<std::uint64_t>();
        chunk.end = c.get<std::uint64_t>();
        chunk.offset = c.get<std::uint64_t>();
        chunk.length = c.get<std::uint64_t>();
        Cursor offsets(c.bytes(c.get<std::uint32_t>()));
        while (!offsets.done()) {
          const auto channel = offsets.get<std::uint16_t>();
          chunk.index_offsets[channel] = offsets.get<std::uint64_t>();
        }
        c.get<std::uint64_t>();  // message_index_length
        chunk.compression = c.string();
        chunk.compressed = c.get<std::uint64_t>();
        chunk.uncompressed = c.get<std::uint64_t>();
        chunks_.push_back(std::move(chunk));
        break;
      }
      case mcap::kMetadataIndex: {
        const auto offset = c.get<std::uint64_t>();
        c.get<std::uint64_t>();
        metadata_offsets_[c.string()] = offset;
        break;
      }
      default:
        break;  // attachment indexes and records of later versions: not ours to read
    }
    return true;
  });
  for (auto& [id, channel] : channels_) {
    const auto schema = schemas_.find(schema_of[id]);
    if (schema != schemas_.end()) channel.schema = schema->second;
  }
  if (!statistics) {
    // Without statistics, count through the message indexes of every chunk.
    for (const McapChunkInfo& chunk : chunks_) {
      read({chunk.start, chunk.end, {}}, [&](const McapMessage& m) {
        ++counts_[m.channel];
        return true;
      });
    }
  }
}

void McapReader::scan() {
  // A file cut short: every record from the start, up to the first that is not whole. A chunk
  // is kept when it is whole and its CRC holds; the Message Index records after it are kept
  // when whole too (a chunk without them is read record by record).
  std::uint64_t at = mcap::kMagicSize;
  std::map<ChannelId, std::uint16_t> schema_of;
  bool first = true;
  while (at + 9 <= size_) {
    const std::string head = read_at(at, 9);
    Cursor h(head);
    const auto opcode = h.get<std::uint8_t>();
    const auto length = h.get<std::uint64_t>();
    if (first && opcode != mcap::kHeader) {
      throw InputError(path_ + ": malformed MCAP: no Header record after the magic");
    }
    first = false;
    if (length > size_ - at - 9) break;  // the unfinished tail
    const std::string content = read_at(at + 9, length);
    Cursor c(content);
    if (opcode == mcap::kDataEnd || opcode == mcap::kFooter) break;
    if (opcode == mcap::kSchema) {
      std::uint16_t id = 0;
      Schema schema = parse_schema(c, id);
      schemas_[id] = std::move(schema);
    } else if (opcode == mcap::kChannel) {
      ChannelId id = 0;
      std::uint16_t schema = 0;
      Channel channel = parse_channel(c, id, schema);
      channels_[id] = std::move(channel);
      schema_of[id] = schema;
    } else if (opcode == mcap::kMetadata) {
      std::string name = c.string();
      scanned_metadata_[name] = c.string_map();
    } else if (opcode == mcap::kChunk) {
      McapChunkInfo chunk;
      const ChunkHeader header = parse_chunk(content);
      std::string records;
      try {
        records = decompress(header, path_ + ": chunk at " + std::to_string(at));
      } catch (const InputError&) {
        break;  // a chunk that did not reach the disk whole ends what can be recovered
      }
      chunk.start = header.start;
      chunk.end = header.end;
      chunk.offset = at;
      chunk.length = 9 + length;
      chunk.compression = header.compression;
      chunk.compressed = header.records.size();
      chunk.uncompressed = header.uncompressed;
      std::set<ChannelId> in_chunk;
      each_record(records, [&](std::uint8_t op, std::string_view record) {
        if (op != mcap::kMessage) return true;
        const ChannelId id = parse_message(record).channel;
        ++counts_[id];
        in_chunk.insert(id);
        return true;
      });
      // Its Message Index records, if they are all there.
      std::uint64_t next = at + 9 + length;
      std::map<ChannelId, std::uint64_t> offsets;
      while (next + 9 <= size_) {
        const std::string index_head = read_at(next, 9);
        Cursor ih(index_head);
        if (ih.get<std::uint8_t>() != mcap::kMessageIndex) break;
        const auto index_length = ih.get<std::uint64_t>();
        if (index_length > size_ - next - 9) break;
        // The channel id's bytes kept alive while the cursor reads them (a Cursor is a view).
        const std::string index_channel =
            read_at(next + 9, std::min<std::uint64_t>(index_length, 2));
        Cursor ic(index_channel);
        offsets[ic.get<std::uint16_t>()] = next;
        next += 9 + index_length;
      }
      // With one of them cut off, the chunk is read record by record (no index: all of it).
      if (offsets.size() == in_chunk.size()) chunk.index_offsets = std::move(offsets);
      start_time_ = chunks_.empty() ? header.start : std::min(start_time_, header.start);
      end_time_ = std::max(end_time_, header.end);
      chunks_.push_back(std::move(chunk));
      at = next;
      continue;
    }
    at += 9 + length;
  }
  for (auto& [id, channel] : channels_) {
    const auto schema = schemas_.find(schema_of[id]);
    if (schema != schemas_.end()) channel.schema = schema->second;
  }
}

std::optional<ChannelId> McapReader::channel(const std::string& topic) const {
  for (const auto& [id, channel] : channels_) {
    if (channel.topic == topic) return id;
  }
  return std::nullopt;
}

std::uint64_t McapReader::message_count() const {
  std::uint64_t total = 0;
  for (const auto& [id, count] : counts_) total += count;
  return total;
}

std::map<std::string, std::string> McapReader::metadata(const std::string& name) const {
  if (const auto it = scanned_metadata_.find(name); it != scanned_metadata_.end()) {
    return it->second;
  }
  const auto it = metadata_offsets_.find(name);
  if (it == metadata_offsets_.end()) return {};
  try {
    const std::string head = read_at(it->second, 9);
    Cursor h(head);
    if (h.get<std::uint8_t>() != mcap::kMetadata) {
      throw InputError(path_ + ": the metadata index of " + name + " points at no metadata");
    }
    const std::string content = read_at(it->second + 9, h.get<std::uint64_t>());
    Cursor c(content);
    c.string();
    return c.string_map();
  } catch (const std::out_of_range& e) {
    throw InputError(path_ + ": malformed metadata record " + name);
  }
}

std::string McapReader::chunk_records(const McapChunkInfo& chunk) const {
  const std::string record = read_at(chunk.offset, chunk.length);
  const std::string what = path_ + ": chunk at " + std::to_string(chunk.offset);
  try {
    Cursor c(record);
    if (c.get<std::uint8_t>() != mcap::kChunk) throw InputError(what + ": not a Chunk record");
    return decompress(parse_chunk(c.bytes(c.get<std::uint64_t>())), what);
  } catch (const std::out_of_range&) {
    throw InputError(what + ": malformed chunk");
  }
}

void McapReader::read(const McapReadOptions& options,
                      const std::function<bool(const McapMessage&)>& visit) const {
  std::set<ChannelId> wanted;
  for (const auto& [id, channel] : channels_) {
    if (options.topics.empty() || options.topics.count(channel.topic)) wanted.insert(id);
  }
  if (wanted.empty()) return;
  // The chunks that overlap the range, by their first log time (then file order).
  std::vector<const McapChunkInfo*> chunks;
  for (const McapChunkInfo& chunk : chunks_) {
    if (chunk.end < options.start || chunk.start > options.end) continue;
    bool any = chunk.index_offsets.empty();
    for (const auto& [channel, offset] : chunk.index_offsets) any = any || wanted.count(channel);
    if (any) chunks.push_back(&chunk);
  }
  std::stable_sort(chunks.begin(), chunks.end(),
                   [](const auto* a, const auto* b) { return a->start < b->start; });

  // A loaded chunk: its records and the (log time, offset) of its wanted messages in order.
  struct Loaded {
    std::string records;
    std::vector<std::pair<std::uint64_t, std::uint64_t>> entries;
    std::size_t next = 0;
    std::size_t order = 0;
  };
  std::vector<std::unique_ptr<Loaded>> loaded;
  auto load = [&](const McapChunkInfo& chunk, std::size_t order) {
    auto l = std::make_unique<Loaded>();
    l->records = chunk_records(chunk);
    l->order = order;
    const std::string what = path_ + ": message index of the chunk at " +
                             std::to_string(chunk.offset);
    try {
      if (!chunk.index_offsets.empty()) {
        for (const auto& [channel, offset] : chunk.index_offsets) {
          if (!wanted.count(channel)) continue;
          const std::string head = read_at(offset, 9);
          Cursor h(head);
          if (h.get<std::uint8_t>() != mcap::kMessageIndex) {
            throw InputError(what + ": not a Message Index record");
          }
          const std::string content = read_at(offset + 9, h.get<std::uint64_t>());
          Cursor c(content);
          c.get<std::uint16_t>();
          Cursor entries(c.bytes(c.get<std::uint32_t>()));
          while (!entries.done()) {
            const auto time = entries.get<std::uint64_t>();
            const auto at = entries.get<std::uint64_t>();
            if (time >= options.start && time <= options.end) l->entries.emplace_back(time, at);
          }
        }
      } else {
        Cursor c(l->records);
        while (!c.done()) {
          const std::size_t at = c.position();
          const auto opcode = c.get<std::uint8_t>();
          const std::string_view content = c.bytes(c.get<std::uint64_t>());
          if (opcode != mcap::kMessage) continue;
          const McapMessage m = parse_message(content);
          if (wanted.count(m.channel) && m.log_time >= options.start && m.log_time <= options.end) {
            l->entries.emplace_back(m.log_time, at);
          }
        }
      }
    } catch (const std::out_of_range&) {
      throw InputError(what + ": malformed");
    }
    std::sort(l->entries.begin(), l->entries.end());
    loaded.push_back(std::move(l));
    return loaded.back().get();
  };
  // Merge the chunks by log time: a chunk is loaded once the smallest time waiting reaches its
  // first message's, so chunks that overlap in time interleave correctly.
  auto later = [](const Loaded* a, const Loaded* b) {
    const auto& x = a->entries[a->next];
    const auto& y = b->entries[b->next];
    return x.first != y.first ? x.first > y.first : a->order > b->order;
  };
  std::priority_queue<Loaded*, std::vector<Loaded*>, decltype(later)> heap(later);
  std::size_t next_chunk = 0;
  for (;;) {
    while (next_chunk < chunks.size() &&
           (heap.empty() ||
            chunks[next_chunk]->start <= heap.top()->entries[heap.top()->next].first)) {
      Loaded* l = load(*chunks[next_chunk], next_chunk);
      ++next_chunk;
      if (!l->entries.empty()) heap.push(l);
    }
    if (heap.empty()) return;
    Loaded* l = heap.top();
    heap.pop();
    const std::uint64_t at = l->entries[l->next].second;
    try {
      Cursor c(std::string_view(l->records).substr(at));
      if (c.get<std::uint8_t>() != mcap::kMessage) {
        throw InputError(path_ + ": a message index points at no Message record");
      }
      if (!visit(parse_message(c.bytes(c.get<std::uint64_t>())))) return;
    } catch (const std::out_of_range&) {
      throw InputError(path_ + ": a message index points past its chunk");
    }
    if (++l->next < l->entries.size()) {
      heap.push(l);
    } else {
      l->records.clear();
      l->records.shrink_to_fit();
    }
  }
}

}  // namespace sextant::record
