#include "sim/ply.h"

#include <cstring>
#include <sstream>

#include "sim/assert.h"
#include "sim/byte_sink.h"
#include "sim/error.h"

namespace seatwin::sim {

std::size_t PlyTable::rows() const {
  if (!float_columns.empty()) return float_columns.front().second.size();
  if (!double_columns.empty()) return double_columns.front().second.size();
  if (!int_columns.empty()) return int_columns.front().second.size();
  return 0;
}

const std::vector<float>* PlyTable::Float(const std::string& name) const {
  for (const auto& [n, c] : float_columns)
    if (n == name) return &c;
  return nullptr;
}

const std::vector<std::int32_t>* PlyTable::Int(const std::string& name) const {
  for (const auto& [n, c] : int_columns)
    if (n == name) return &c;
  return nullptr;
}

const std::vector<double>* PlyTable::Double(const std::string& name) const {
  for (const auto& [n, c] : double_columns)
    if (n == name) return &c;
  return nullptr;
}

PlyRowWriter::PlyRowWriter(ByteSink* sink, const std::vector<std::string>& float_names,
                           const std::vector<std::string>& int_names, std::size_t rows,
                           const std::vector<std::string>& comments)
    : PlyRowWriter(sink, float_names, {}, int_names, rows, comments) {}

PlyRowWriter::PlyRowWriter(ByteSink* sink, const std::vector<std::string>& float_names,
                           const std::vector<std::string>& double_names, const std::vector<std::string>& int_names,
                           std::size_t rows, const std::vector<std::string>& comments)
    : sink_(sink), floats_(float_names.size()), doubles_(double_names.size()), ints_(int_names.size()), rows_(rows) {
  SEATWIN_DEMAND(sink != nullptr && floats_ + doubles_ + ints_ <= 32);
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\n";
  for (const auto& c : comments) h << "comment " << c << "\n";
  h << "element vertex " << rows << "\n";
  for (const auto& name : float_names) h << "property float " << name << "\n";
  for (const auto& name : double_names) h << "property double " << name << "\n";
  for (const auto& name : int_names) h << "property int " << name << "\n";
  h << "end_header\n";
  const std::string header = h.str();
  sink_->Write(header.data(), header.size());
}

void PlyRowWriter::Row(std::span<const float> f, std::span<const std::int32_t> i) {
  SEATWIN_DEMAND(doubles_ == 0 && f.size() == floats_ && i.size() == ints_ && written_ < rows_);
  // one row, interleaved, one write
  char row[32 * 4];
  if (floats_ > 0) std::memcpy(row, f.data(), 4 * floats_);  // (an empty span's data() may be null)
  if (ints_ > 0) std::memcpy(row + 4 * floats_, i.data(), 4 * ints_);
  sink_->Write(row, 4 * (floats_ + ints_));
  ++written_;
}

void PlyRowWriter::Row(std::span<const float> f, std::span<const double> d, std::span<const std::int32_t> i) {
  SEATWIN_DEMAND(f.size() == floats_ && d.size() == doubles_ && i.size() == ints_ && written_ < rows_);
  char row[32 * 8];
  if (floats_ > 0) std::memcpy(row, f.data(), 4 * floats_);  // (an empty span's data() may be null)
  if (doubles_ > 0) std::memcpy(row + 4 * floats_, d.data(), 8 * doubles_);
  if (ints_ > 0) std::memcpy(row + 4 * floats_ + 8 * doubles_, i.data(), 4 * ints_);
  sink_->Write(row, 4 * floats_ + 8 * doubles_ + 4 * ints_);
  ++written_;
}

void PlyRowWriter::Finish() const { SEATWIN_DEMAND(written_ == rows_); }

std::string PlyToBinary(const PlyTable& t, const std::vector<std::string>& comments) {
  const std::size_t n = t.rows();
  for (const auto& [name, c] : t.float_columns) SEATWIN_DEMAND(c.size() == n);
  for (const auto& [name, c] : t.int_columns) SEATWIN_DEMAND(c.size() == n);
  for (const auto& [name, c] : t.double_columns) SEATWIN_DEMAND(c.size() == n);
  std::vector<std::string> fnames, dnames, inames;
  for (const auto& [name, c] : t.float_columns) fnames.push_back(name);
  for (const auto& [name, c] : t.double_columns) dnames.push_back(name);
  for (const auto& [name, c] : t.int_columns) inames.push_back(name);
  StringSink out;
  out.Reserve(256 + n * (4 * (fnames.size() + inames.size()) + 8 * dnames.size()));
  // rows, interleaved
  PlyRowWriter w(&out, fnames, dnames, inames, n, comments);
  std::vector<float> f(fnames.size());
  std::vector<double> dv(dnames.size());
  std::vector<std::int32_t> iv(inames.size());
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < f.size(); ++k) f[k] = t.float_columns[k].second[i];
    for (std::size_t k = 0; k < dv.size(); ++k) dv[k] = t.double_columns[k].second[i];
    for (std::size_t k = 0; k < iv.size(); ++k) iv[k] = t.int_columns[k].second[i];
    w.Row(f, dv, iv);
  }
  w.Finish();
  return out.Take();
}

PlyTable PlyFromBinary(const std::string& bytes, const std::string& file) {
  const std::size_t end = bytes.find("end_header\n");
  if (bytes.rfind("ply\n", 0) != 0 || end == std::string::npos)
    throw InputError(FileLocation{file}, "not a PLY file (missing 'ply' magic or 'end_header')");
  std::istringstream h(bytes.substr(0, end));
  std::string line;
  std::size_t n = 0;
  enum class Type { kFloat, kDouble, kInt };
  std::vector<Type> props;
  PlyTable t;
  int lineno = 0;
  while (std::getline(h, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string w;
    ls >> w;
    if (w == "format") {
      std::string f;
      ls >> f;
      if (f != "binary_little_endian")
        throw InputError(FileLocation{file, lineno, 1}, "PLY format", "binary_little_endian", "'" + f + "'");
    } else if (w == "element") {
      std::string e;
      ls >> e >> n;
      if (e != "vertex") throw InputError(FileLocation{file, lineno, 1}, "PLY element", "vertex", "'" + e + "'");
    } else if (w == "property") {
      std::string type, name;
      ls >> type >> name;
      if (type == "float" || type == "float32") {
        props.push_back(Type::kFloat);
        t.float_columns.push_back({name, {}});
      } else if (type == "double" || type == "float64") {
        props.push_back(Type::kDouble);
        t.double_columns.push_back({name, {}});
      } else if (type == "int" || type == "int32") {
        props.push_back(Type::kInt);
        t.int_columns.push_back({name, {}});
      } else {
        throw InputError(FileLocation{file, lineno, 1}, "PLY property type", "float, double or int", "'" + type + "'");
      }
    }
  }
  // the announced rows must be in the file: checked before anything is allocated (no overflow of n × row);
  // the columns in their file order (PlyToBinary writes floats, doubles, ints)
  std::size_t row_bytes = 0;
  for (Type p : props) row_bytes += p == Type::kDouble ? 8 : 4;
  const std::size_t body = end + std::strlen("end_header\n");
  if (n > 0 && (row_bytes == 0 || n > (bytes.size() - body) / row_bytes))
    throw InputError(FileLocation{file}, "truncated PLY body: " + std::to_string(n) + " rows announced, " +
                                             std::to_string(bytes.size() - body) + " bytes of " +
                                             std::to_string(row_bytes) + "-byte rows found");
  for (auto& [name, c] : t.float_columns) c.resize(n);
  for (auto& [name, c] : t.int_columns) c.resize(n);
  for (auto& [name, c] : t.double_columns) c.resize(n);
  const char* p = bytes.data() + body;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t fi = 0, di = 0, ii = 0;
    for (Type type : props) {
      if (type == Type::kFloat) {
        std::memcpy(&t.float_columns[fi++].second[i], p, 4);
        p += 4;
      } else if (type == Type::kDouble) {
        std::memcpy(&t.double_columns[di++].second[i], p, 8);
        p += 8;
      } else {
        std::memcpy(&t.int_columns[ii++].second[i], p, 4);
        p += 4;
      }
    }
  }
  return t;
}

}  // namespace seatwin::sim
