#pragma once
/// @file
/// Writing and reading the dataset's CSV files (docs/dataset.md): a header line, then rows of fields with the
/// dataset's number formatting — times as seconds with 9 decimals, numbers as the shortest text that reads
/// back exactly — so equal values give byte-identical files.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "sim/dataset.h"
#include "sim/error.h"
#include "sim/pose.h"

namespace seatwin::sim {

class CsvWriter {
 public:
  /// `header`: the comma-separated column names (written as the first line).
  explicit CsvWriter(const std::string& header) : out_(header) { out_ += '\n'; }
  CsvWriter& Time(TimeNs t) {
    // FormatSeconds's text: seconds with 9 decimals
    Separate();
    const bool neg = t < 0;
    const std::uint64_t a = neg ? static_cast<std::uint64_t>(-t) : static_cast<std::uint64_t>(t);
    char buf[48];
    char* p = buf;
    if (neg) *p++ = '-';
    p = std::to_chars(p, buf + sizeof(buf), a / 1000000000ull).ptr;
    *p++ = '.';
    std::uint64_t frac = a % 1000000000ull;
    for (int d = 8; d >= 0; --d, frac /= 10) p[d] = static_cast<char>('0' + frac % 10);
    out_.append(buf, static_cast<std::size_t>(p + 9 - buf));
    return *this;
  }
  CsvWriter& Num(double v) {
    if (!std::isfinite(v)) return Field(FormatDouble(v));
    // FormatDouble's text, appended in place
    Separate();
    char buf[64];
    const auto res = std::to_chars(buf, buf + sizeof(buf), v);
    out_.append(buf, static_cast<std::size_t>(res.ptr - buf));
    return *this;
  }
  CsvWriter& Int(long long v) {
    Separate();
    char buf[24];
    const auto res = std::to_chars(buf, buf + sizeof(buf), v);
    out_.append(buf, static_cast<std::size_t>(res.ptr - buf));
    return *this;
  }
  /// A text field, written as it is. @pre `s` holds no ',' and no newline
  CsvWriter& Text(std::string_view s) {
    Separate();
    out_.append(s.data(), s.size());
    return *this;
  }
  /// Six fields x y z φ θ ψ.
  CsvWriter& Pose(const PoseVec& X) {
    for (int k = 0; k < 6; ++k) Num(X[k]);
    return *this;
  }
  /// Three fields.
  CsvWriter& Vec3(const Eigen::Vector3d& v) { return Num(v.x()).Num(v.y()).Num(v.z()); }
  void EndRow() {
    out_ += '\n';
    first_ = true;
  }
  const std::string& str() const { return out_; }

 private:
  void Separate() {
    if (!first_) out_ += ',';
    first_ = false;
  }
  CsvWriter& Field(const std::string& s) { return Text(s); }
  std::string out_;
  bool first_ = true;
};

/// Reads a dataset CSV row by row and field by field, checking each field as it is taken. Every refusal is
/// an InputError at `file:line:col` (col: the field's first character, 1-based) naming the column
/// (docs/dataset.md, "Rejected records"):
///  - a first line other than `header`, or an empty file;
///  - a row whose number of fields differs from the header's;
///  - a last row without its newline (every row our writers emit ends with one: the file was cut);
///  - a time (`Time`) that is not seconds with up to 9 decimals, or not later than the previous row's
///    (a non-monotonic or a duplicated record);
///  - a number (`Num`) that does not parse, or is not finite (nan, inf) unless the column allows it
///    (`NonFinite::kAllowed`: a statistic that is undefined, written as FormatDouble's nan, inf, -inf);
///  - an integer (`Int`) that does not parse as a whole decimal number;
///  - a flag (`Flag`) other than 0 or 1;
///  - a text field (`Text`) the caller refuses (`Refuse`: a name outside its set, say).
/// Blank lines and a '\r' before a newline are accepted.
class CsvReader {
 public:
  /// Whether a numeric column may hold nan, inf or -inf.
  enum class NonFinite { kRefused, kAllowed };

  /// @pre `text` outlives the reader
  CsvReader(std::string_view text, const std::string& header, std::string file) : text_(text), file_(std::move(file)) {
    for (std::size_t a = 0;;) {
      const std::size_t comma = header.find(',', a);
      names_.push_back(header.substr(a, comma == std::string::npos ? std::string::npos : comma - a));
      if (comma == std::string::npos) break;
      a = comma + 1;
    }
    if (text_.empty()) throw InputError(FileLocation{file_}, "CSV header", "'" + header + "'", "an empty file");
    ReadLine();
    if (row_ != header)
      throw InputError(FileLocation{file_, 1, 1}, "CSV header", "'" + header + "'", "'" + std::string(row_) + "'");
    CheckTerminated();
  }

  /// Moves to the next data row (its field count checked); false after the last.
  bool NextRow() {
    while (ReadLine()) {
      CheckTerminated();
      if (row_.empty()) continue;
      const std::size_t n = static_cast<std::size_t>(std::count(row_.begin(), row_.end(), ',')) + 1;
      if (n != names_.size()) {
        const std::string where = n < names_.size() ? " (the row ends before column '" + names_[n] + "')"
                                                    : " (more than the header)";
        throw InputError(FileLocation{file_, line_, 1}, "CSV row", std::to_string(names_.size()) + " fields",
                         std::to_string(n) + where);
      }
      next_ = 0, field_ = 0;
      return true;
    }
    return false;
  }

  /// The next field as a time stamp, which must be later than the previous row's.
  TimeNs Time() {
    const std::string_view f = Take();
    TimeNs t = 0;
    try {
      t = ParseSeconds(std::string(f));
    } catch (const InputError&) {
      Fail("a time in seconds (up to 9 decimals)", Quoted(f));
    }
    if (has_prev_ && t <= prev_t_) {
      const std::string prev = "later than line " + std::to_string(prev_line_) + "'s " + FormatSeconds(prev_t_);
      if (t == prev_t_) Fail("a time " + prev, "the same time again (a duplicated record)");
      Fail("a time " + prev + " (time stamps must increase)", FormatSeconds(t));
    }
    has_prev_ = true, prev_t_ = t, prev_line_ = line_;
    return t;
  }

  /// The next field as a number: finite unless `non_finite` allows nan and ±inf.
  double Num(NonFinite non_finite = NonFinite::kRefused) {
    const std::string_view f = Take();
    double v = 0.0;
    const auto res = std::from_chars(f.data(), f.data() + f.size(), v);
    bool ok = res.ec == std::errc() && res.ptr == f.data() + f.size();
    if (res.ec == std::errc::result_out_of_range && res.ptr == f.data() + f.size()) {
      const std::string s(f);  // below the normal range: strtod gives the subnormal (or 0); above: ±inf
      v = std::strtod(s.c_str(), nullptr);
      ok = true;
    }
    if (!ok) Fail("a number", Quoted(f));
    if (!std::isfinite(v) && non_finite == NonFinite::kRefused) Fail("a finite number", Quoted(f));
    return v;
  }

  /// The next field as a whole decimal number.
  long long Int() {
    const std::string_view f = Take();
    long long v = 0;
    const auto res = std::from_chars(f.data(), f.data() + f.size(), v);
    if (res.ec != std::errc() || res.ptr != f.data() + f.size()) Fail("an integer", Quoted(f));
    return v;
  }

  /// The next field as it is written (the caller checks it; `Refuse` reports it).
  std::string_view Text() { return Take(); }

  /// Refuses the field taken last: an InputError at its file:line:col naming its column.
  [[noreturn]] void Refuse(const std::string& expected, std::string_view found) const { Fail(expected, Quoted(found)); }

  /// The next field as a flag: 0 or 1.
  bool Flag() {
    const std::string_view f = Take();
    if (f != "0" && f != "1") Fail("0 or 1", Quoted(f));
    return f == "1";
  }

  /// An upper bound on the number of data rows (to reserve).
  std::size_t MaxRows() const { return static_cast<std::size_t>(std::count(text_.begin(), text_.end(), '\n')); }

 private:
  // the next line into row_ (without its newline and '\r'); false at the end of the text
  bool ReadLine() {
    if (pos_ >= text_.size()) return false;
    ++line_;
    const std::size_t nl = text_.find('\n', pos_);
    row_ = text_.substr(pos_, nl == std::string_view::npos ? std::string_view::npos : nl - pos_);
    pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
    if (!row_.empty() && row_.back() == '\r') row_.remove_suffix(1);
    unterminated_ = nl == std::string_view::npos && !row_.empty();
    return true;
  }
  void CheckTerminated() const {
    if (unterminated_)
      throw InputError(FileLocation{file_, line_, static_cast<int>(row_.size()) + 1}, "CSV row",
                       "a newline ending the row", "the end of the file (the file is truncated)");
  }
  std::string_view Take() {
    const std::size_t comma = row_.find(',', next_);
    col_ = static_cast<int>(next_) + 1;
    const std::string_view f = row_.substr(next_,
                                           comma == std::string_view::npos ? std::string_view::npos : comma - next_);
    next_ = comma == std::string_view::npos ? row_.size() : comma + 1;
    ++field_;
    return f;
  }
  // the field in quotes (built by appends: GCC 12 warns falsely on "'" + std::string inlined here)
  static std::string Quoted(std::string_view f) {
    std::string q(1, '\'');
    q.append(f);
    q += '\'';
    return q;
  }
  [[noreturn]] void Fail(const std::string& expected, const std::string& found) const {
    throw InputError(FileLocation{file_, line_, col_}, names_[field_ - 1], expected, found);
  }

  std::string_view text_;
  std::string file_;
  std::vector<std::string> names_;
  std::size_t pos_ = 0;        // start of the next line
  int line_ = 0;               // 1-based number of row_
  std::string_view row_;       // the current line
  bool unterminated_ = false;  // row_ is the last line and has no newline
  std::size_t next_ = 0;       // offset of the next field in row_
  std::size_t field_ = 0;      // fields taken from row_
  int col_ = 0;                // column of the last field taken
  bool has_prev_ = false;
  TimeNs prev_t_ = 0;
  int prev_line_ = 0;
};

}  // namespace seatwin::sim
