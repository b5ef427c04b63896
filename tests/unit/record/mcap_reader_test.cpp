// The reader of Sextant's MCAP files: everything written read back in log-time order, time
// ranges read through the indexes (only the chunks that overlap), a file cut at any byte
// keeps exactly its complete chunks, and a corrupt chunk or summary is an InputError naming
// the file, never a crash.
#include "sextant/record/mcap_reader.h"

#include <gtest/gtest.h>

#include <random>
#include <tuple>

#include "sextant/base/error.h"
#include "sextant/record/mcap_writer.h"
#include "support/files.h"

namespace sextant::record {
namespace {

using testing::slurp;
using testing::test_dir;

using Written = std::tuple<std::uint64_t, ChannelId, std::string>;  // log time, channel, data

struct File {
  std::string path;
  std::vector<Written> messages;            // in log-time order
  std::vector<std::vector<Written>> chunks;  // the messages of each chunk, as written
};

/// Three channels, `count` messages of random size, log times mostly increasing (with some
/// out of order), small chunks.
File write_file(const std::string& name, int count, int seed = 1) {
  File f;
  f.path = (test_dir() / name).string();
  std::mt19937_64 rng(seed);
  McapWriterOptions options;
  options.chunk_size = 2000;
  McapWriter writer(f.path, options);
  std::vector<ChannelId> ids;
  for (const char* topic : {"/a", "/b", "/c"}) {
    ids.push_back(writer.add_channel(Channel{topic, "json", Schema{"S", "jsonschema", "{}"}, {}}));
  }
  writer.metadata("sextant.run", {{"agents", "8"}, {"edges", "[[0,1]]"}});
  std::uint64_t written = writer.bytes_written();
  std::vector<Written> pending;
  for (int k = 0; k < count; ++k) {
    const ChannelId channel = ids[rng() % 3];
    const std::uint64_t time = 1000 * k + (rng() % 4 == 0 ? rng() % 3000 : 0);
    std::string data(1 + rng() % 300, 'x');
    for (char& c : data) c = static_cast<char>('a' + rng() % 26);
    writer.write(channel, time, time + 1, data);
    f.messages.emplace_back(time, channel, data);
    pending.emplace_back(time, channel, data);
    if (writer.bytes_written() != written) {  // a chunk was written, this message its last
      written = writer.bytes_written();
      f.chunks.push_back(std::move(pending));
      pending.clear();
    }
  }
  writer.close();
  if (!pending.empty()) f.chunks.push_back(std::move(pending));
  std::stable_sort(f.messages.begin(), f.messages.end(),
                   [](const Written& x, const Written& y) { return std::get<0>(x) < std::get<0>(y); });
  return f;
}

std::vector<Written> read_all(const McapReader& reader, const McapReadOptions& options = {}) {
  std::vector<Written> out;
  reader.read(options, [&](const McapMessage& m) {
    out.emplace_back(m.log_time, m.channel, std::string(m.data));
    EXPECT_EQ(m.publish_time, m.log_time + 1);
    return true;
  });
  return out;
}

/// The messages of `all` with log time in [start, end] (compared as sorted sets: the order of
/// equal times is the reader's).
std::vector<Written> between(std::vector<Written> all, std::uint64_t start, std::uint64_t end) {
  std::vector<Written> out;
  for (const Written& w : all) {
    if (std::get<0>(w) >= start && std::get<0>(w) <= end) out.push_back(w);
  }
  return out;
}

std::vector<Written> sorted(std::vector<Written> v) {
  std::sort(v.begin(), v.end());
  return v;
}

TEST(Unit, McapReaderReadsBackEverythingInLogTimeOrder) {
  const File f = write_file("all.mcap", 600);
  const McapReader reader(f.path);
  EXPECT_TRUE(reader.complete());
  EXPECT_EQ(reader.channels().size(), 3u);
  EXPECT_EQ(reader.channel("/b").value(), 1);
  EXPECT_FALSE(reader.channel("/nope"));
  EXPECT_EQ(reader.channels().at(2).schema.name, "S");
  EXPECT_EQ(reader.message_count(), 600u);
  EXPECT_GT(reader.chunks().size(), 10u);
  EXPECT_EQ(reader.metadata("sextant.run").at("edges"), "[[0,1]]");
  EXPECT_TRUE(reader.metadata("none").empty());
  const std::vector<Written> got = read_all(reader);
  ASSERT_EQ(got.size(), f.messages.size());
  for (std::size_t k = 1; k < got.size(); ++k) EXPECT_LE(std::get<0>(got[k - 1]), std::get<0>(got[k]));
  EXPECT_EQ(sorted(got), sorted(f.messages));
}

TEST(Unit, McapReaderReadsATimeRangeThroughTheIndexes) {
  const File f = write_file("range.mcap", 600, 2);
  const McapReader reader(f.path);
  for (const auto& [start, end] : std::vector<std::pair<std::uint64_t, std::uint64_t>>{
           {0, 0}, {250000, 260000}, {599000, UINT64_MAX}, {123456, 123456}, {0, UINT64_MAX}}) {
    const std::vector<Written> got = read_all(reader, {start, end, {}});
    EXPECT_EQ(sorted(got), sorted(between(f.messages, start, end))) << start << " " << end;
  }
  // One topic.
  const std::vector<Written> b = read_all(reader, {0, UINT64_MAX, {"/b"}});
  std::vector<Written> expected;
  for (const Written& w : f.messages) {
    if (std::get<1>(w) == 1) expected.push_back(w);
  }
  EXPECT_EQ(sorted(b), sorted(expected));
  // Stopping early.
  int seen = 0;
  reader.read({}, [&](const McapMessage&) { return ++seen < 5; });
  EXPECT_EQ(seen, 5);
}

TEST(Unit, McapReaderKeepsTheCompleteChunksOfAFileCutShort) {
  const File f = write_file("whole.mcap", 300, 3);
  const std::string bytes = slurp(f.path);
  const McapReader whole(f.path);
  ASSERT_EQ(whole.chunks().size(), f.chunks.size());
  ASSERT_GT(f.chunks.size(), 5u);
  const std::string cut_path = (test_dir() / "cut.mcap").string();
  // Cut at every 97th byte, and at each chunk's end, one byte either side.
  std::vector<std::uint64_t> cuts;
  for (std::uint64_t at = 0; at < bytes.size(); at += 97) cuts.push_back(at);
  for (const McapChunkInfo& c : whole.chunks()) {
    const std::uint64_t end = c.offset + c.length;
    cuts.insert(cuts.end(), {end - 1, end, end + 1});
  }
  const std::uint64_t first_chunk = whole.chunks().front().offset;
  for (const std::uint64_t at : cuts) {
    testing::write(cut_path, bytes.substr(0, at));
    // What must be recovered: the messages of every chunk whose record is whole before `at`.
    std::vector<Written> wanted;
    std::size_t complete = 0;
    for (std::size_t c = 0; c < f.chunks.size(); ++c) {
      if (whole.chunks()[c].offset + whole.chunks()[c].length > at) break;
      ++complete;
      wanted.insert(wanted.end(), f.chunks[c].begin(), f.chunks[c].end());
    }
    if (at < 8) {  // not even the magic: not an MCAP file, an error naming it
      EXPECT_THROW(McapReader{cut_path}, InputError);
      continue;
    }
    const McapReader reader(cut_path);
    EXPECT_FALSE(reader.complete()) << at;
    EXPECT_EQ(reader.chunks().size(), complete) << at;
    if (at >= first_chunk) {  // the schemas, channels and metadata come first
      EXPECT_EQ(reader.channels().size(), 3u) << at;
      EXPECT_EQ(reader.metadata("sextant.run").at("agents"), "8") << at;
    }
    EXPECT_EQ(reader.message_count(), wanted.size()) << at;
    EXPECT_EQ(sorted(read_all(reader)), sorted(wanted)) << at;
  }
}

TEST(Unit, McapReaderRefusesCorruptFiles) {
  const File f = write_file("good.mcap", 300, 4);
  const std::string bytes = slurp(f.path);
  const std::string bad = (test_dir() / "bad.mcap").string();
  testing::write(bad, "not an mcap file at all, just text");
  EXPECT_THROW(McapReader{bad}, InputError);
  // A flipped byte inside a chunk: the read of that chunk fails (CRC or zstd), naming the file.
  const McapReader good(f.path);
  const McapChunkInfo& chunk = good.chunks()[3];
  std::string corrupt = bytes;
  corrupt[chunk.offset + chunk.length - 5] ^= 0x20;
  testing::write(bad, corrupt);
  const McapReader reader(bad);  // the summary is intact
  try {
    read_all(reader);
    FAIL() << "a corrupt chunk was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  // A flipped byte in the summary: its CRC does not hold.
  corrupt = bytes;
  corrupt[bytes.size() - 60] ^= 0x01;
  testing::write(bad, corrupt);
  EXPECT_THROW(McapReader{bad}, InputError);
}

}  // namespace
}  // namespace sextant::record
