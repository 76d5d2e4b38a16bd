#pragma once
/// @file
/// Writing the dataset's CSV files (docs/dataset.md): a header line, then rows of fields with the
/// dataset's number formatting — times as seconds with 9 decimals, numbers as the shortest text that reads
/// back exactly — so equal values give byte-identical files.

#include <sstream>
#include <string>

#include "sim/dataset.h"
#include "sim/pose.h"

namespace seatwin::sim {

class CsvWriter {
 public:
  /// `header`: the comma-separated column names (written as the first line).
  explicit CsvWriter(const std::string& header) { out_ << header << '\n'; }
  CsvWriter& Time(TimeNs t) { return Field(FormatSeconds(t)); }
  CsvWriter& Num(double v) { return Field(FormatDouble(v)); }
  CsvWriter& Int(long long v) { return Field(std::to_string(v)); }
  /// Six fields x y z φ θ ψ.
  CsvWriter& Pose(const PoseVec& X) {
    for (int k = 0; k < 6; ++k) Num(X[k]);
    return *this;
  }
  /// Three fields.
  CsvWriter& Vec3(const Eigen::Vector3d& v) { return Num(v.x()).Num(v.y()).Num(v.z()); }
  void EndRow() {
    out_ << '\n';
    first_ = true;
  }
  std::string str() const { return out_.str(); }

 private:
  CsvWriter& Field(const std::string& s) {
    if (!first_) out_ << ',';
    out_ << s;
    first_ = false;
    return *this;
  }
  std::ostringstream out_;
  bool first_ = true;
};

}  // namespace seatwin::sim
