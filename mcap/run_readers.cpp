#include "mcap/run_readers.h"

#include <cstring>
#include <sstream>

#include "sim/csv.h"
#include "sim/dataset.h"
#include "sim/error.h"
#include "sim/sensor_streams.h"

namespace seatwin::mcap {

namespace fs = std::filesystem;

LineBlocks::LineBlocks(const fs::path& file, int header_lines) : in_(file, std::ios::binary) {
  if (!in_) throw sim::InputError(sim::FileLocation{file.string()}, "cannot open file for reading");
  for (int k = 0; k < header_lines; ++k) {
    std::string line;
    if (!std::getline(in_, line)) break;
    header_ += line + (in_.eof() ? "" : "\n");
    ++next_line_;
  }
  first_line_ = next_line_;
}

bool LineBlocks::Next(std::string* block) {
  if (eof_ && carry_.empty()) return false;
  std::string text = std::move(carry_);
  carry_.clear();
  std::size_t end = text.rfind('\n');
  while (!eof_ && (end == std::string::npos || text.size() < kBlockBytes)) {
    const std::size_t old = text.size();
    text.resize(old + kBlockBytes);
    in_.read(text.data() + old, static_cast<std::streamsize>(kBlockBytes));
    text.resize(old + static_cast<std::size_t>(in_.gcount()));
    eof_ = in_.gcount() == 0 || in_.eof();
    end = text.rfind('\n');
  }
  if (!eof_ && end != std::string::npos) {  // the unfinished line goes to the next block
    carry_ = text.substr(end + 1);
    text.resize(end + 1);
  }
  if (text.empty() && produced_) return false;
  produced_ = true;  // (a file of only its header is one block: sim checks the header)
  first_line_ = next_line_;
  for (char c : text) next_line_ += c == '\n';
  *block = header_ + text;
  return true;
}

template <class T>
bool TextRecords<T>::Refill() {
  std::string block;
  while (blocks_.Next(&block)) {
    try {
      records_ = parse_(block, file_);
    } catch (const sim::InputError& e) {
      sim::FileLocation at = e.where();
      if (at.line > 0) at.line += blocks_.first_line() - (header_ ? 2 : 1);
      at.file = file_;
      throw e.Relocated(at);
    }
    i_ = 0;
    if (!records_.empty()) return true;
  }
  return false;
}

template <class T>
bool TextRecords<T>::Next() {
  if (started_ && i_ + 1 < records_.size()) {
    ++i_;
    return true;
  }
  if (started_ && !records_.empty()) last_t_ = records_.back().t_ns;
  started_ = true;
  if (!Refill()) return false;
  if (last_t_ && records_[0].t_ns <= *last_t_)
    throw sim::InputError(sim::FileLocation{file_, blocks_.first_line(), 1}, "t_s",
                          "a time later than the line before's " + sim::FormatSeconds(*last_t_),
                          sim::FormatSeconds(records_[0].t_ns));
  return true;
}

template class TextRecords<sim::DvlSample>;
template class TextRecords<sim::AhrsSample>;
template class TextRecords<sim::DepthSample>;
template class TextRecords<sim::UsblFix>;
template class TextRecords<sim::GpsFix>;
template class TextRecords<sim::TrajectorySample>;

namespace {

constexpr BinaryLayout kPingLayout{"SWPING1", 80, 20, 5 * 4 + 1, "ping_index"};
constexpr BinaryLayout kStripeLayout{"SWLSTR1", 28, 24, 3 * 4, "image_index"};

}  // namespace

template <class Rec>
BinaryRecords<Rec>::BinaryRecords(const fs::path& file, const BinaryLayout& layout, Parse parse)
    : file_(file.string()), layout_(layout), parse_(parse), in_(file, std::ios::binary) {
  if (!in_) throw sim::InputError(sim::FileLocation{file_}, "cannot open file for reading");
  size_ = fs::file_size(file);
  char magic[8] = {};
  in_.read(magic, 8);
  if (in_.gcount() != 8 || std::memcmp(magic, layout_.magic, 8) != 0)
    throw sim::InputError(sim::FileLocation{file_}, "file header", std::string("magic '") + layout_.magic + "'",
                          "something else");
}

// the next whole record's bytes (its item count checked against the file's size before reading)
template <class Rec>
bool BinaryRecords<Rec>::ReadRecord(std::string* record, std::uint64_t* offset) {
  if (offset_ == size_) return false;
  *offset = offset_;
  const auto fail = [&](const std::string& what) {
    throw sim::InputError(sim::FileLocation{file_},
                          "byte " + std::to_string(offset_) + " (record " + std::to_string(record_) + "): " + what);
  };
  const std::size_t fixed = layout_.fixed_bytes, item = layout_.item_bytes;
  if (size_ - offset_ < fixed) fail("a record cut short (the file is truncated)");
  record->resize(fixed);
  in_.read(record->data(), static_cast<std::streamsize>(fixed));
  std::uint32_t n = 0;
  std::memcpy(&n, record->data() + layout_.count_offset, 4);
  if (n > (size_ - offset_ - fixed) / item)
    fail("key 'n': " + std::to_string(n) + " items need more bytes than the file holds (truncated, or garbled)");
  record->resize(fixed + n * item);
  in_.read(record->data() + fixed, static_cast<std::streamsize>(n * item));
  if (!in_) fail("read error");
  offset_ += record->size();
  ++record_;
  return true;
}

template <class Rec>
bool BinaryRecords<Rec>::Next() {
  std::string record;
  std::uint64_t at = 0;
  if (!ReadRecord(&record, &at)) return false;
  std::vector<Rec> one;
  const std::string where = "byte " + std::to_string(at) + " (record " + std::to_string(record_ - 1);
  try {
    one = parse_(std::string(layout_.magic, 8) + record, file_);
  } catch (const sim::InputError& e) {
    throw sim::InputError(sim::FileLocation{file_}, "in the record at " + where + "; sim counts from it): " + e.body());
  }
  std::uint64_t index = 0;
  std::memcpy(&index, record.data() + 8, 8);
  if (have_previous_ && (one[0].t_ns <= current_.t_ns || index <= index_))
    throw sim::InputError(sim::FileLocation{file_},
                          where + "): t_ns and " + layout_.index_name + " must increase from record to record");
  current_ = std::move(one[0]);
  index_ = index;
  have_previous_ = true;
  return true;
}

template <class Rec>
bool BinaryRecords<Rec>::NextHeaderOnly(sim::TimeNs* t_ns, std::uint64_t* index) {
  std::string record;
  std::uint64_t at = 0;
  if (!ReadRecord(&record, &at)) return false;
  std::memcpy(t_ns, record.data(), 8);
  std::memcpy(index, record.data() + 8, 8);
  return true;
}

template class BinaryRecords<sim::MbesPing>;
template class BinaryRecords<sim::LaserStripes>;

PingRecords::PingRecords(const fs::path& file) : BinaryRecords(file, kPingLayout, sim::PingsFromBinary) {}
StripeRecords::StripeRecords(const fs::path& file) : BinaryRecords(file, kStripeLayout, sim::LaserStripesFromBinary) {}

namespace {

// est/submaps.csv's header (scenarios/run_eval.cpp writes it): the version with ping spans and DR covariance
std::string SubmapsHeader() {
  std::ostringstream h;
  h << "index,id,t_center_s,x_dr_m,y_dr_m,z_dr_m,roll_dr_rad,pitch_dr_rad,yaw_dr_rad,"
       "x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad";
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) h << ",P" << r << c;
  h << ",first_ping,last_ping";
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) h << ",P_dr" << r << c;
  return h.str();
}

sim::Matrix6d UpperTriangle(sim::CsvReader* csv) {
  sim::Matrix6d P;
  for (int a = 0; a < 6; ++a)
    for (int b = a; b < 6; ++b) P(a, b) = P(b, a) = csv->Num();
  return P;
}

}  // namespace

std::vector<SubmapCovariance> ReadSubmapCovariances(const fs::path& run_dir) {
  const fs::path file = run_dir / "est/submaps.csv", pings = run_dir / "sensors/mbes/pings.bin";
  if (!fs::exists(file) || !fs::exists(pings)) return {};
  const std::string text = sim::ReadFile(file);
  if (text.compare(0, text.find('\n'), SubmapsHeader()) != 0) return {};  // (the version without spans)
  sim::CsvReader csv(text, SubmapsHeader(), file.string());
  std::vector<SubmapCovariance> out;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> spans;
  while (csv.NextRow()) {
    for (int k = 0; k < 15; ++k) csv.Num();  // index, id, centre time, the two poses
    SubmapCovariance s;
    s.P_slam = UpperTriangle(&csv);
    const auto first = static_cast<std::uint64_t>(csv.Num()), last = static_cast<std::uint64_t>(csv.Num());
    s.P_dr = UpperTriangle(&csv);
    s.has_dr = true;
    spans.emplace_back(first, last);
    out.push_back(s);
  }
  // the ping times of the spans' ends (submaps in ping order; pings.bin in ping_index order)
  PingRecords reader(pings);
  sim::TimeNs t = 0;
  std::uint64_t index = 0;
  std::size_t k = 0;
  bool first_side = true;
  while (k < out.size() && reader.NextHeaderOnly(&t, &index)) {
    while (k < out.size() && index == (first_side ? spans[k].first : spans[k].second)) {
      (first_side ? out[k].first_ns : out[k].last_ns) = t;
      if (!first_side) ++k;
      first_side = !first_side;
    }
  }
  if (k < out.size())
    throw sim::InputError(sim::FileLocation{file.string()}, "first_ping/last_ping",
                          "ping indices of " + pings.string() + " in increasing order",
                          "submap " + std::to_string(k) + "'s span not found");
  return out;
}

}  // namespace seatwin::mcap
