// The MCAP writer against the bytes of the specification (mcap.dev/spec), checked here by
// hand: magic, the Header, the Schema and Channel records ahead of any chunk, the Chunk's CRC
// over its decompressed records, one Message Index per channel in log-time order, the Data
// End's CRC over everything before it, the Summary's groups and the Footer's CRC. (The tests
// of tests/mcap read whole runs with the MCAP project's own reader.)
#include "sextant/record/mcap_writer.h"

#include <gtest/gtest.h>
#include <zstd.h>

#include <map>

#include "mcap_format.h"
#include "sextant/base/error.h"
#include "support/files.h"

namespace sextant::record {
namespace {

using mcap::Cursor;
using testing::slurp;
using testing::test_dir;

struct Record {
  std::uint8_t opcode;
  std::uint64_t offset;
  std::string content;
};

std::vector<Record> records(std::string_view bytes, std::uint64_t base) {
  std::vector<Record> out;
  Cursor c(bytes);
  while (!c.done()) {
    const std::uint64_t at = base + c.position();
    const auto opcode = c.get<std::uint8_t>();
    out.push_back({opcode, at, std::string(c.bytes(c.get<std::uint64_t>()))});
  }
  return out;
}

Channel channel(const std::string& topic, const std::string& schema) {
  return Channel{topic, "json", Schema{schema, "jsonschema", "{}"}, {{"k", "v"}}};
}

TEST(Unit, McapWriterWritesTheRecordsOfTheSpecification) {
  const std::string path = (test_dir() / "a.mcap").string();
  McapWriterOptions options;
  options.chunk_size = 300;  // several chunks
  {
    McapWriter writer(path, options);
    const ChannelId a = writer.add_channel(channel("/a", "A"));
    const ChannelId b = writer.add_channel(channel("/b", "A"));  // the same schema
    EXPECT_NE(a, b);
    writer.metadata("sextant.run", {{"agents", "3"}});
    for (int k = 0; k < 40; ++k) {
      // /b's log times go back and forth: its index must be sorted anyway.
      writer.write(a, 1000 * k, 1000 * k + 1, "{\"k\":" + std::to_string(k) + "}");
      writer.write(b, k % 2 ? 1000 * k - 500 : 1000 * k + 500, 7, "b");
    }
    writer.close();
  }
  const std::string file = slurp(path);
  ASSERT_GT(file.size(), 16u);
  EXPECT_EQ(file.substr(0, 8), std::string(mcap::kMagic, 8));
  EXPECT_EQ(file.substr(file.size() - 8), std::string(mcap::kMagic, 8));
  const std::vector<Record> all = records(std::string_view(file).substr(8, file.size() - 16), 8);
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all.front().opcode, mcap::kHeader);
  EXPECT_EQ(all.back().opcode, mcap::kFooter);

  std::map<std::uint8_t, int> count;
  std::uint64_t data_end = 0;
  std::size_t first_chunk = all.size();
  std::map<ChannelId, std::uint64_t> messages;
  for (std::size_t k = 0; k < all.size(); ++k) {
    const Record& r = all[k];
    ++count[r.opcode];
    if (r.opcode == mcap::kChunk && first_chunk == all.size()) first_chunk = k;
    if (r.opcode == mcap::kDataEnd) data_end = r.offset;
    if (r.opcode != mcap::kChunk || data_end) continue;
    // The chunk: its CRC over the decompressed records, then a Message Index per channel.
    Cursor c(r.content);
    const auto start = c.get<std::uint64_t>(), end = c.get<std::uint64_t>();
    const auto size = c.get<std::uint64_t>();
    const auto crc = c.get<std::uint32_t>();
    EXPECT_EQ(c.string(), "zstd");
    const std::string_view compressed = c.bytes(c.get<std::uint64_t>());
    std::string inner(size, '\0');
    ASSERT_EQ(ZSTD_decompress(inner.data(), size, compressed.data(), compressed.size()), size);
    EXPECT_EQ(mcap::crc32(0, inner), crc);
    std::map<ChannelId, std::vector<std::pair<std::uint64_t, std::uint64_t>>> in_chunk;
    for (const Record& m : records(inner, 0)) {
      ASSERT_EQ(m.opcode, mcap::kMessage);
      Cursor mc(m.content);
      const auto id = mc.get<std::uint16_t>();
      mc.get<std::uint32_t>();
      const auto log = mc.get<std::uint64_t>();
      EXPECT_GE(log, start);
      EXPECT_LE(log, end);
      in_chunk[id].emplace_back(log, m.offset);
      ++messages[id];
    }
    std::size_t next = k + 1;
    for (auto& [id, entries] : in_chunk) {
      ASSERT_LT(next, all.size());
      ASSERT_EQ(all[next].opcode, mcap::kMessageIndex);
      Cursor ic(all[next].content);
      EXPECT_EQ(ic.get<std::uint16_t>(), id);
      Cursor e(ic.bytes(ic.get<std::uint32_t>()));
      std::vector<std::pair<std::uint64_t, std::uint64_t>> indexed;
      while (!e.done()) {
        const auto log = e.get<std::uint64_t>();
        indexed.emplace_back(log, e.get<std::uint64_t>());
      }
      std::stable_sort(entries.begin(), entries.end(),
                       [](const auto& x, const auto& y) { return x.first < y.first; });
      EXPECT_EQ(indexed, entries);
      ++next;
    }
  }
  EXPECT_GE(count[mcap::kChunk], 4);
  EXPECT_EQ(count[mcap::kSchema], 2);   // one in the data section, one in the summary
  EXPECT_EQ(count[mcap::kChannel], 4);  // two and two
  EXPECT_EQ(count[mcap::kStatistics], 1);
  EXPECT_EQ(count[mcap::kChunkIndex], count[mcap::kChunk]);
  EXPECT_EQ(count[mcap::kMetadata], 1);
  EXPECT_EQ(count[mcap::kMetadataIndex], 1);
  EXPECT_EQ((messages == std::map<ChannelId, std::uint64_t>{{0, 40}, {1, 40}}), true);
  // Schemas and channels precede every chunk (a file cut short still names its channels).
  for (std::size_t k = first_chunk; k < all.size() && all[k].offset < data_end; ++k) {
    EXPECT_NE(all[k].opcode, mcap::kChannel);
    EXPECT_NE(all[k].opcode, mcap::kSchema);
  }
  // Data End: the CRC of every byte before it.
  ASSERT_GT(data_end, 0u);
  const Record& end = *std::find_if(all.begin(), all.end(),
                                    [](const Record& r) { return r.opcode == mcap::kDataEnd; });
  EXPECT_EQ(Cursor(end.content).get<std::uint32_t>(), mcap::crc32(0, file.data(), data_end));
  // Footer: summary start, summary offset start, the CRC from the summary to its own field.
  Cursor footer(all.back().content);
  const auto summary_start = footer.get<std::uint64_t>();
  const auto offsets_start = footer.get<std::uint64_t>();
  const auto summary_crc = footer.get<std::uint32_t>();
  EXPECT_EQ(summary_start, data_end + 1 + 8 + 4);
  EXPECT_EQ(summary_crc, mcap::crc32(0, file.data() + summary_start,
                                      file.size() - 8 - 4 - summary_start));
  // Every summary record lies in the group a Summary Offset names, grouped by opcode.
  std::map<std::uint8_t, std::pair<std::uint64_t, std::uint64_t>> groups;
  for (const Record& r : all) {
    if (r.opcode != mcap::kSummaryOffset) continue;
    EXPECT_GE(r.offset, offsets_start);
    Cursor c(r.content);
    const auto opcode = c.get<std::uint8_t>();
    const auto start = c.get<std::uint64_t>();
    groups[opcode] = {start, start + c.get<std::uint64_t>()};
  }
  EXPECT_EQ(groups.size(), 5u);  // schema, channel, statistics, chunk index, metadata index
  for (const Record& r : all) {
    if (r.offset < summary_start || r.offset >= offsets_start) continue;
    ASSERT_TRUE(groups.count(r.opcode)) << int(r.opcode);
    EXPECT_GE(r.offset, groups[r.opcode].first);
    EXPECT_LE(r.offset + 9 + r.content.size(), groups[r.opcode].second);
  }
}

TEST(Unit, McapWriterWithoutCompressionAndWithNothingWritten) {
  const std::string path = (test_dir() / "empty.mcap").string();
  McapWriterOptions options;
  options.zstd_level = 0;
  {
    McapWriter writer(path, options);
    writer.add_channel(channel("/a", "A"));
  }  // closed by the destructor
  const std::string file = slurp(path);
  EXPECT_EQ(file.substr(file.size() - 8), std::string(mcap::kMagic, 8));
  {
    McapWriter writer(path, options);
    const ChannelId a = writer.add_channel(channel("/a", "A"));
    writer.write(a, 5, 5, "x");
    writer.close();
    writer.close();  // once
    EXPECT_DEATH(writer.write(a, 6, 6, "y"), "internal error: !closed_ failed");
  }
  bool uncompressed = false;
  const std::string again = slurp(path);
  for (const Record& r : records(std::string_view(again).substr(8, again.size() - 16), 8)) {
    if (r.opcode != mcap::kChunk) continue;
    Cursor c(r.content);
    c.get<std::uint64_t>();
    c.get<std::uint64_t>();
    c.get<std::uint64_t>();
    c.get<std::uint32_t>();
    uncompressed = c.string().empty();
  }
  EXPECT_TRUE(uncompressed);
}

/// The compressed bytes of every chunk of an MCAP file.
std::uint64_t compressed_chunk_bytes(const std::string& file) {
  std::uint64_t bytes = 0;
  for (const Record& r : records(std::string_view(file).substr(8, file.size() - 16), 8)) {
    if (r.opcode != mcap::kChunk) continue;
    Cursor c(r.content);
    for (int k = 0; k < 3; ++k) c.get<std::uint64_t>();
    c.get<std::uint32_t>();
    EXPECT_EQ(c.string(), "zstd");
    bytes += c.get<std::uint64_t>();
  }
  return bytes;
}

TEST(Unit, McapWriterMatchesTextAcrossTheWholeChunk) {
  // What keeps run.mcap small (docs/recording.md): a row repeats much of the rows before it
  // (the axes, the graph's indices, the ghost's points), further back than zstd level 1's own
  // window of 512 KiB. Here a message of 1.9 MiB of random digits, written twice into one chunk:
  // the second copy must cost next to nothing, as it does when the window spans the chunk
  // (with level 1's own window it costs as much as the first).
  std::string digits;
  std::uint64_t state = 88172645463325252u;  // xorshift64
  while (digits.size() < (19u << 20) / 10) {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    digits += static_cast<char>('0' + state % 10);
  }
  auto write = [&](const std::string& name, int copies) {
    const std::string path = (test_dir() / name).string();
    McapWriterOptions options;
    options.chunk_max_age_s = 1e9;  // one chunk, however slow the machine
    McapWriter writer(path, options);
    const ChannelId a = writer.add_channel(channel("/a", "A"));
    for (int copy = 0; copy < copies; ++copy) writer.write(a, copy, copy, digits);
    writer.close();
    return slurp(path);
  };
  const std::string once = write("once.mcap", 1), twice = write("twice.mcap", 2);
  const std::uint64_t one = compressed_chunk_bytes(once), two = compressed_chunk_bytes(twice);
  ASSERT_GT(one, digits.size() / 3);  // random digits: about log2(10) / 8 of a byte each
  EXPECT_LT(two, one + one / 10) << "the second copy, 1.9 MiB back in the chunk, is not matched";
}

TEST(Unit, McapWriterRefusesAFileItCannotCreate) {
  const std::string blocker = (test_dir() / "file").string();
  testing::write(blocker, "x");
  try {
    McapWriter writer(blocker + "/run.mcap");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(blocker + "/run.mcap"), std::string::npos) << e.what();
  }
  McapWriter writer((test_dir() / "ok.mcap").string());
  EXPECT_DEATH(writer.write(3, 0, 0, "no such channel"), "internal error: channel < channels_ failed");
}

TEST(Unit, McapCrc32IsZlibsCrc) {
  // The check value of CRC-32/ISO-HDLC, and chaining equals one pass (slicing-by-8 and tail).
  EXPECT_EQ(mcap::crc32(0, "123456789", 9), 0xCBF43926u);
  std::string bytes;
  for (int k = 0; k < 1000; ++k) bytes += static_cast<char>(k * 37 + (k >> 3));
  for (std::size_t cut : {0u, 1u, 7u, 8u, 13u, 999u}) {
    EXPECT_EQ(mcap::crc32(mcap::crc32(0, bytes.data(), cut), bytes.data() + cut, bytes.size() - cut),
              mcap::crc32(0, bytes));
  }
}

}  // namespace
}  // namespace sextant::record
