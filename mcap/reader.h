#pragma once
/// @file
/// An MCAP reader for import: walks the file's records in order (so a file without a summary reads too),
/// opening chunks (uncompressed, zstd, lz4 frames) and checking every CRC the file carries (chunk records,
/// attachments, the data section). Layout: mcap/writer.h and docs/mcap.md.
///
/// Every defect is a `sim::InputError` naming the file and the byte offset of the record (and, inside a
/// chunk, the offset of the inner record): bad magic, a record that runs past the end of the file or of its
/// chunk, a field that runs past its record, a wrong CRC, an unknown compression, a message on an unknown
/// channel, a file without a Footer (truncated). Never a crash; nothing is read beyond the buffer.

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace seatwin::mcap {

struct McapChannel {
  std::uint16_t id = 0;
  std::string topic, message_encoding, schema_name, schema_encoding, schema_text;
};

struct McapMessage {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::string_view data;  ///< into McapFile's storage
  std::string where;      ///< "byte N" or "byte N (chunk at byte M)", for errors
};

struct McapFile {
  std::string profile;
  std::map<std::uint16_t, McapChannel> channels;
  std::vector<McapMessage> messages;               ///< in file order
  std::map<std::string, std::string> attachments;  ///< by name
  std::deque<std::string> storage;                 ///< the file and the decompressed chunks
};

/// The chunks of one file may claim at most kMcapUnpackFreeBytes + kMaxMcapExpansion × its size uncompressed
/// in total (a decompression bomb, or a size field of 4 GiB in a few bytes, is refused before its allocation;
/// docs/reliability.md). Real bags compress sensor data 2–10×.
constexpr std::uint64_t kMcapUnpackFreeBytes = std::uint64_t{64} << 20;
constexpr std::uint64_t kMaxMcapExpansion = 256;

/// Reads a whole MCAP file held in `bytes`. @throws sim::InputError (located) for any defect.
McapFile ReadMcap(std::string bytes, const std::string& file_for_errors);

}  // namespace seatwin::mcap
