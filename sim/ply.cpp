#include "sim/ply.h"

#include <cstring>
#include <sstream>

#include "sim/assert.h"
#include "sim/error.h"

namespace seatwin::sim {

std::size_t PlyTable::rows() const {
  if (!float_columns.empty()) return float_columns.front().second.size();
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

std::string PlyToBinary(const PlyTable& t, const std::vector<std::string>& comments) {
  const std::size_t n = t.rows();
  for (const auto& [name, c] : t.float_columns) SEATWIN_DEMAND(c.size() == n);
  for (const auto& [name, c] : t.int_columns) SEATWIN_DEMAND(c.size() == n);
  // header
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\n";
  for (const auto& c : comments) h << "comment " << c << "\n";
  h << "element vertex " << n << "\n";
  for (const auto& [name, c] : t.float_columns) h << "property float " << name << "\n";
  for (const auto& [name, c] : t.int_columns) h << "property int " << name << "\n";
  h << "end_header\n";
  std::string out = h.str();
  // rows, interleaved
  const std::size_t row_bytes = 4 * (t.float_columns.size() + t.int_columns.size());
  const std::size_t start = out.size();
  out.resize(start + n * row_bytes);
  char* p = out.data() + start;
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto& [name, c] : t.float_columns) std::memcpy(p, &c[i], 4), p += 4;
    for (const auto& [name, c] : t.int_columns) std::memcpy(p, &c[i], 4), p += 4;
  }
  return out;
}

PlyTable PlyFromBinary(const std::string& bytes, const std::string& file) {
  const std::size_t end = bytes.find("end_header\n");
  if (bytes.rfind("ply\n", 0) != 0 || end == std::string::npos)
    throw InputError(FileLocation{file}, "not a PLY file (missing 'ply' magic or 'end_header')");
  std::istringstream h(bytes.substr(0, end));
  std::string line;
  std::size_t n = 0;
  std::vector<std::pair<std::string, bool>> props;  // name, is_float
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
        props.emplace_back(name, true);
        t.float_columns.push_back({name, {}});
      } else if (type == "int" || type == "int32") {
        props.emplace_back(name, false);
        t.int_columns.push_back({name, {}});
      } else {
        throw InputError(FileLocation{file, lineno, 1}, "PLY property type", "float or int", "'" + type + "'");
      }
    }
  }
  // columns must be floats first, then ints (as written)
  const std::size_t row_bytes = 4 * props.size();
  const std::size_t body = end + std::strlen("end_header\n");
  if (bytes.size() < body + n * row_bytes)
    throw InputError(FileLocation{file}, "truncated PLY body: " + std::to_string(n) + " rows announced");
  for (auto& [name, c] : t.float_columns) c.resize(n);
  for (auto& [name, c] : t.int_columns) c.resize(n);
  const char* p = bytes.data() + body;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t fi = 0, ii = 0;
    for (const auto& [name, is_float] : props) {
      if (is_float) std::memcpy(&t.float_columns[fi++].second[i], p, 4);
      else std::memcpy(&t.int_columns[ii++].second[i], p, 4);
      p += 4;
    }
  }
  return t;
}

}  // namespace seatwin::sim
