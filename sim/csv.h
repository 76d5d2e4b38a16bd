#pragma once
/// @file
/// Writing the dataset's CSV files (docs/dataset.md): a header line, then rows of fields with the
/// dataset's number formatting — times as seconds with 9 decimals, numbers as the shortest text that reads
/// back exactly — so equal values give byte-identical files.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>

#include "sim/dataset.h"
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
  CsvWriter& Field(const std::string& s) {
    Separate();
    out_.append(s.data(), s.size());
    return *this;
  }
  std::string out_;
  bool first_ = true;
};

}  // namespace seatwin::sim
