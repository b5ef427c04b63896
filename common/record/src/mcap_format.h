#pragma once
// The bytes of MCAP (mcap.dev/spec, major version 0) that the writer and the reader share:
// opcodes, little-endian fields, strings and maps, and the CRC-32 every CRC field uses.

#include <cstdint>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>

namespace sextant::record::mcap {

inline constexpr char kMagic[] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};
inline constexpr std::size_t kMagicSize = sizeof kMagic;
/// The footer record (opcode, length, two offsets, the CRC) and the trailing magic.
inline constexpr std::size_t kFooterRecordSize = 1 + 8 + 8 + 8 + 4;

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// CRC-32 (ISO-HDLC, zlib's): crc32(crc32(0, a), b) == crc32(0, a + b).
std::uint32_t crc32(std::uint32_t crc, const void* data, std::size_t size);
inline std::uint32_t crc32(std::uint32_t crc, std::string_view bytes) {
  return crc32(crc, bytes.data(), bytes.size());
}

// Appending fields.
template <class T>
void put(std::string& out, T value) {
  static_assert(std::is_unsigned_v<T>);
  char bytes[sizeof(T)];
  for (std::size_t k = 0; k < sizeof(T); ++k) bytes[k] = static_cast<char>(value >> (8 * k));
  out.append(bytes, sizeof(T));
}
inline void put_string(std::string& out, std::string_view s) {
  put<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  out.append(s);
}
inline void put_map(std::string& out, const std::map<std::string, std::string>& map) {
  std::string entries;
  for (const auto& [key, value] : map) {
    put_string(entries, key);
    put_string(entries, value);
  }
  put_string(out, entries);  // a uint32 byte length, then the entries
}
/// A whole record: opcode, content length, content.
inline void put_record(std::string& out, Opcode opcode, std::string_view content) {
  put<std::uint8_t>(out, opcode);
  put<std::uint64_t>(out, content.size());
  out.append(content);
}

/// Reading fields from a byte range; throws std::out_of_range past its end (the reader turns
/// that into an InputError naming the file).
class Cursor {
 public:
  explicit Cursor(std::string_view bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T value = 0;
    for (std::size_t k = 0; k < sizeof(T); ++k) {
      value |= static_cast<T>(static_cast<std::uint8_t>(bytes_[at_ + k])) << (8 * k);
    }
    at_ += sizeof(T);
    return value;
  }
  std::string_view bytes(std::uint64_t size) {
    need(size);
    const std::string_view out = bytes_.substr(at_, size);
    at_ += size;
    return out;
  }
  std::string string() { return std::string(bytes(get<std::uint32_t>())); }
  std::map<std::string, std::string> string_map() {
    Cursor entries(bytes(get<std::uint32_t>()));
    std::map<std::string, std::string> map;
    while (!entries.done()) {
      std::string key = entries.string();
      map[key] = entries.string();
    }
    return map;
  }
  bool done() const { return at_ == bytes_.size(); }
  std::size_t left() const { return bytes_.size() - at_; }
  std::size_t position() const { return at_; }

 private:
  void need(std::uint64_t size) const {
    if (size > bytes_.size() - at_) throw std::out_of_range("record ends early");
  }
  std::string_view bytes_;
  std::size_t at_ = 0;
};

}  // namespace sextant::record::mcap
