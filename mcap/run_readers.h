#pragma once
/// @file
/// The run directory's files read record by record, for an export in bounded memory (export.h): a file is
/// read in blocks of whole lines (text) or whole records (pings.bin), each block parsed by sim/'s own
/// validating readers (sim/dataset.h), so a record is accepted exactly when `seatwin slam` would accept it.
/// At most one block per reader is in memory (≈ kBlockBytes of text and its records). Errors keep their
/// location in the file: a CSV/TUM error its file:line:col, a pings.bin error the byte offset and record
/// number of the block it is in (sim's message then counts from that block). Order across blocks (time
/// stamps and ping indices must increase) is checked here as sim checks it inside a block.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sim/gaussian.h"
#include "sim/records.h"

namespace seatwin::mcap {

/// Text read per block (a block ends at a line end; a longer line is read whole).
inline constexpr std::size_t kBlockBytes = std::size_t{1} << 18;

/// A text file in blocks of whole lines; the first `header_lines` lines are kept and given to every block.
class LineBlocks {
 public:
  LineBlocks(const std::filesystem::path& file, int header_lines);
  /// The next block: the header lines, then whole lines (the last one as the file has it: a file cut
  /// mid-line ends without a newline). False at the end of the file.
  bool Next(std::string* block);
  /// File line number of the block's first line after the header (1-based).
  int first_line() const { return first_line_; }

 private:
  std::ifstream in_;
  std::string header_, carry_;
  int first_line_ = 1, next_line_ = 1;
  bool eof_ = false, produced_ = false;
};

/// Records of one text file (CSV with a header, or TUM), parsed block by block with `parse`.
template <class T>
class TextRecords {
 public:
  using Parse = std::function<std::vector<T>(const std::string& text, const std::string& file)>;
  TextRecords(const std::filesystem::path& file, Parse parse, bool has_header)
      : file_(file.string()), blocks_(file, has_header ? 1 : 0), parse_(std::move(parse)), header_(has_header) {}
  /// Moves to the next record; false after the last. @throws sim::InputError (located in the file).
  bool Next();
  const T& Current() const { return records_[i_]; }

 private:
  bool Refill();
  std::string file_;
  LineBlocks blocks_;
  Parse parse_;
  bool header_;
  std::vector<T> records_;
  std::size_t i_ = 0;
  bool started_ = false;
  std::optional<sim::TimeNs> last_t_;
};

/// The layout of one of sim/'s binary record files: an 8-byte magic, then records of `fixed_bytes` (t_ns int64
/// at 0, a counter uint64 at 8 named `index_name`, the item count n uint32 at `count_offset`) and n items of
/// `item_bytes` each (docs/dataset.md).
struct BinaryLayout {
  const char* magic;
  std::size_t fixed_bytes, count_offset, item_bytes;
  const char* index_name;
};

/// A binary record file, one record at a time, each parsed by sim's own reader `parse` (on the magic and that
/// record) and checked to increase in t_ns and its counter from record to record. Errors name the record's
/// byte offset and number; a count n beyond the bytes left is refused before anything is read or allocated.
template <class Rec>
class BinaryRecords {
 public:
  using Parse = std::vector<Rec> (*)(const std::string& bytes, const std::string& file);
  BinaryRecords(const std::filesystem::path& file, const BinaryLayout& layout, Parse parse);
  /// Moves to the next record; false after the last. @throws sim::InputError (located in the file).
  bool Next();
  const Rec& Current() const { return current_; }
  /// Only the next record's time and counter (its items skipped, not checked).
  bool NextHeaderOnly(sim::TimeNs* t_ns, std::uint64_t* index);

 private:
  bool ReadRecord(std::string* record, std::uint64_t* offset);
  std::string file_;
  BinaryLayout layout_;
  Parse parse_;
  std::ifstream in_;
  std::uint64_t size_ = 0, offset_ = 8, record_ = 0;
  Rec current_;
  std::uint64_t index_ = 0;
  bool have_previous_ = false;
};

/// sensors/mbes/pings.bin, one ping at a time (sim::PingsFromBinary on each record).
class PingRecords : public BinaryRecords<sim::MbesPing> {
 public:
  explicit PingRecords(const std::filesystem::path& file);
};

/// sensors/laser_scanner/stripes.bin, one mirror step at a time (sim::LaserStripesFromBinary on each record).
class StripeRecords : public BinaryRecords<sim::LaserStripes> {
 public:
  explicit StripeRecords(const std::filesystem::path& file);
};

/// One submap of est/submaps.csv as the export needs it: the time span of its pings and the covariances of
/// its pose X_WI (on [x y z φ θ ψ], W = world_ned): the DR one and the corrected (SLAM) one.
struct SubmapCovariance {
  sim::TimeNs first_ns = 0, last_ns = 0;
  sim::Matrix6d P_dr = sim::Matrix6d::Zero(), P_slam = sim::Matrix6d::Zero();
  bool has_dr = false;
};

/// est/submaps.csv with the ping times from pings.bin (empty when either file is missing, or the file is of
/// the version without ping spans). @throws sim::InputError for a malformed file.
std::vector<SubmapCovariance> ReadSubmapCovariances(const std::filesystem::path& run_dir);

}  // namespace seatwin::mcap
