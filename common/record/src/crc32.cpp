// CRC-32 of MCAP's CRC fields (the polynomial of zlib and PNG): libdeflate's, which folds with
// the carry-less multiply where the CPU has it. The writer checksums every chunk's records on
// the recording thread, so the checksum must cost little beside the compression (a table
// per byte, or eight, took a sixth of that thread's time: docs/performance.md, "Recording").
#include <libdeflate.h>

#include "mcap_format.h"

namespace sextant::record::mcap {

std::uint32_t crc32(std::uint32_t crc, const void* data, std::size_t size) {
  return libdeflate_crc32(crc, data, size);
}

}  // namespace sextant::record::mcap
