#include "sim/dataset.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>

#include "sim/assert.h"
#include "sim/byte_sink.h"
#include "sim/csv.h"
#include "sim/error.h"

namespace seatwin::sim {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------- number formatting

std::string FormatDouble(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

std::string FormatSeconds(TimeNs t_ns) {
  const bool neg = t_ns < 0;
  const std::uint64_t a = neg ? static_cast<std::uint64_t>(-t_ns) : static_cast<std::uint64_t>(t_ns);
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%s%llu.%09llu", neg ? "-" : "", static_cast<unsigned long long>(a / 1000000000ull),
                static_cast<unsigned long long>(a % 1000000000ull));
  return buf;
}

TimeNs ParseSeconds(const std::string& text) {
  // integer part and up to 9 fractional digits, parsed exactly; more digits are rounded
  std::size_t i = 0;
  bool neg = false;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) neg = text[i++] == '-';
  std::int64_t whole = 0, frac = 0;
  int frac_digits = 0;
  bool any = false;
  for (; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i, any = true)
    whole = whole * 10 + (text[i] - '0');
  if (i < text.size() && text[i] == '.') {
    ++i;
    for (; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i, any = true) {
      if (frac_digits < 9) {
        frac = frac * 10 + (text[i] - '0');
        ++frac_digits;
      } else if (frac_digits == 9) {
        if (text[i] >= '5') ++frac;  // round at the 10th digit
        ++frac_digits;
      }
    }
  }
  if (!any || i != text.size()) throw InputError(FileLocation{}, "", "a time in seconds", "'" + text + "'");
  for (int d = std::min(frac_digits, 9); d < 9; ++d) frac *= 10;
  const TimeNs t = whole * kNsPerSecond + frac;
  return neg ? -t : t;
}

// ---------------------------------------------------------------- files

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(FileLocation{path.string()}, "cannot open file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteFile(const fs::path& path, const std::string& content) { WriteFileAtomically(path, content); }

// ---------------------------------------------------------------- manifest

std::string ManifestToJson(const Manifest& m) {
  json j;
  j["seatwin_version"] = m.seatwin_version;
  j["source_revision"] = m.source_revision;
  j["random_seed"] = m.random_seed;
  j["scenario_name"] = m.scenario_name;
  j["streams"] = m.streams;
  j["warnings"] = m.warnings;
  j["complete"] = m.complete;
  j["created_utc"] = m.created_utc;
  return j.dump(2) + "\n";
}

namespace {

json ParseJson(const std::string& text, const std::string& file) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(FileLocation{file}, std::string("syntax error in JSON: ") + e.what());
  }
}

template <class T>
T JsonGet(const json& j, const char* key, const std::string& file) {
  if (!j.contains(key)) throw InputError(FileLocation{file}, key, "the key to be present", "nothing");
  try {
    return j.at(key).get<T>();
  } catch (const json::exception& e) {
    throw InputError(FileLocation{file}, key, "a value of the right type", j.at(key).dump());
  }
}

}  // namespace

Manifest ManifestFromJson(const std::string& text, const std::string& file) {
  const json j = ParseJson(text, file);
  Manifest m;
  m.seatwin_version = JsonGet<std::string>(j, "seatwin_version", file);
  m.source_revision = JsonGet<std::string>(j, "source_revision", file);
  m.random_seed = JsonGet<std::uint64_t>(j, "random_seed", file);
  m.scenario_name = JsonGet<std::string>(j, "scenario_name", file);
  m.streams = JsonGet<std::vector<std::string>>(j, "streams", file);
  m.warnings = JsonGet<std::map<std::string, std::int64_t>>(j, "warnings", file);
  m.complete = JsonGet<bool>(j, "complete", file);
  m.created_utc = JsonGet<std::string>(j, "created_utc", file);
  return m;
}

// ---------------------------------------------------------------- CSV helpers

namespace {

// splits CSV text into rows of fields, checking the header and the column count
std::vector<std::vector<std::string>> ParseCsv(const std::string& text, const std::string& header,
                                               const std::string& file) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  std::size_t ncols = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (lineno == 1) {
      if (line != header) throw InputError(FileLocation{file, 1, 1}, "CSV header", "'" + header + "'", "'" + line + "'");
      ncols = static_cast<std::size_t>(std::count(header.begin(), header.end(), ',')) + 1;
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      fields.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (fields.size() != ncols)
      throw InputError(FileLocation{file, lineno, 1}, "CSV row", std::to_string(ncols) + " columns",
                       std::to_string(fields.size()));
    rows.push_back(std::move(fields));
  }
  if (lineno == 0) throw InputError(FileLocation{file}, "CSV header", "'" + header + "'", "an empty file");
  return rows;
}

double ToDouble(const std::string& s, const std::string& file, std::size_t row, std::size_t col) {
  if (s == "nan") return std::nan("");
  if (s == "inf") return INFINITY;
  if (s == "-inf") return -INFINITY;
  double v = 0;
  auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size())
    throw InputError(FileLocation{file, static_cast<int>(row) + 2, static_cast<int>(col) + 1}, "CSV field",
                     "a number", "'" + s + "'");
  return v;
}

TimeNs ToTime(const std::string& s, const std::string& file, std::size_t row) {
  try {
    return ParseSeconds(s);
  } catch (const InputError&) {
    throw InputError(FileLocation{file, static_cast<int>(row) + 2, 1}, "t_s", "a time in seconds", "'" + s + "'");
  }
}

// a row reader that walks the columns left to right
struct RowReader {
  const std::vector<std::string>& f;
  const std::string& file;
  std::size_t row;
  std::size_t col = 0;
  TimeNs Time() { return ToTime(f[col++], file, row); }
  double Num() {
    const double v = ToDouble(f[col], file, row, col);
    ++col;
    return v;
  }
  bool Flag() { return Num() != 0.0; }
};

constexpr const char* kDvlHeader =
    "t_s,valid,three_beam,vx_S_mps,vy_S_mps,vz_S_mps,altitude_m,"
    "r0_m,r1_m,r2_m,r3_m,vr0_mps,vr1_mps,vr2_mps,vr3_mps,ok0,ok1,ok2,ok3";
constexpr const char* kAhrsHeader = "t_s,roll_rad,pitch_rad,yaw_rad,wx_S_radps,wy_S_radps,wz_S_radps";
constexpr const char* kDepthHeader = "t_s,pressure_pa,depth_m";
constexpr const char* kUsblHeader = "t_s,valid,slant_range_m,bearing_rad,elevation_rad,x_W_m,y_W_m,z_W_m";
constexpr const char* kVelHeader = "t_s,u_mps,v_mps,w_mps,p_radps,q_radps,r_radps";

}  // namespace

std::string DvlToCsv(const std::vector<DvlSample>& samples) {
  CsvWriter w(kDvlHeader);
  for (const auto& s : samples) {
    w.Time(s.t_ns).Int(s.valid).Int(s.three_beam).Num(s.v_S.x()).Num(s.v_S.y()).Num(s.v_S.z()).Num(s.altitude_m);
    for (float r : s.beam_range_m) w.Num(r);
    for (float v : s.beam_velocity_mps) w.Num(v);
    for (auto ok : s.beam_valid) w.Int(ok);
    w.EndRow();
  }
  return w.str();
}

std::vector<DvlSample> DvlFromCsv(const std::string& text, const std::string& file) {
  std::vector<DvlSample> out;
  const auto rows = ParseCsv(text, kDvlHeader, file);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    RowReader r{rows[i], file, i};
    DvlSample s;
    s.t_ns = r.Time();
    s.valid = r.Flag();
    s.three_beam = r.Flag();
    s.v_S.x() = r.Num(), s.v_S.y() = r.Num(), s.v_S.z() = r.Num();
    s.altitude_m = r.Num();
    for (auto& v : s.beam_range_m) v = static_cast<float>(r.Num());
    for (auto& v : s.beam_velocity_mps) v = static_cast<float>(r.Num());
    for (auto& v : s.beam_valid) v = static_cast<std::uint8_t>(r.Num());
    out.push_back(s);
  }
  return out;
}

std::string AhrsToCsv(const std::vector<AhrsSample>& samples) {
  CsvWriter w(kAhrsHeader);
  for (const auto& s : samples) {
    w.Time(s.t_ns).Num(s.rpy_rad[0]).Num(s.rpy_rad[1]).Num(s.rpy_rad[2]);
    w.Num(s.w_S_radps[0]).Num(s.w_S_radps[1]).Num(s.w_S_radps[2]).EndRow();
  }
  return w.str();
}

std::vector<AhrsSample> AhrsFromCsv(const std::string& text, const std::string& file) {
  std::vector<AhrsSample> out;
  const auto rows = ParseCsv(text, kAhrsHeader, file);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    RowReader r{rows[i], file, i};
    AhrsSample s;
    s.t_ns = r.Time();
    for (int k = 0; k < 3; ++k) s.rpy_rad[k] = r.Num();
    for (int k = 0; k < 3; ++k) s.w_S_radps[k] = r.Num();
    out.push_back(s);
  }
  return out;
}

std::string DepthToCsv(const std::vector<DepthSample>& samples) {
  CsvWriter w(kDepthHeader);
  for (const auto& s : samples) w.Time(s.t_ns).Num(s.pressure_pa).Num(s.depth_m).EndRow();
  return w.str();
}

std::vector<DepthSample> DepthFromCsv(const std::string& text, const std::string& file) {
  std::vector<DepthSample> out;
  const auto rows = ParseCsv(text, kDepthHeader, file);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    RowReader r{rows[i], file, i};
    DepthSample s;
    s.t_ns = r.Time();
    s.pressure_pa = r.Num();
    s.depth_m = r.Num();
    out.push_back(s);
  }
  return out;
}

std::string UsblToCsv(const std::vector<UsblFix>& fixes) {
  CsvWriter w(kUsblHeader);
  for (const auto& s : fixes) {
    w.Time(s.t_ns).Int(s.valid).Num(s.slant_range_m).Num(s.bearing_rad).Num(s.elevation_rad);
    w.Num(s.p_W.x()).Num(s.p_W.y()).Num(s.p_W.z()).EndRow();
  }
  return w.str();
}

std::vector<UsblFix> UsblFromCsv(const std::string& text, const std::string& file) {
  std::vector<UsblFix> out;
  const auto rows = ParseCsv(text, kUsblHeader, file);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    RowReader r{rows[i], file, i};
    UsblFix s;
    s.t_ns = r.Time();
    s.valid = r.Flag();
    s.slant_range_m = r.Num();
    s.bearing_rad = r.Num();
    s.elevation_rad = r.Num();
    for (int k = 0; k < 3; ++k) s.p_W[k] = r.Num();
    out.push_back(s);
  }
  return out;
}

// ---------------------------------------------------------------- trajectories

namespace {

// appends the shortest round-trip text of v (FormatDouble's text) without a temporary string
void AppendDouble(std::string* out, double v) {
  if (!std::isfinite(v)) {
    *out += FormatDouble(v);
    return;
  }
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, static_cast<std::size_t>(res.ptr - buf));
}

// one TUM row the slow, general way (istream semantics; the reference for the fast path below)
TrajectorySample TumRowSlow(const std::string& line, const std::string& file, int lineno) {
  std::istringstream ls(line);
  std::string t;
  double v[7];
  ls >> t;
  for (double& x : v) ls >> x;
  if (!ls) throw InputError(FileLocation{file, lineno, 1}, "TUM row", "'t x y z qx qy qz qw'", "'" + line + "'");
  TrajectorySample s;
  try {
    s.t_ns = ParseSeconds(t);
  } catch (const InputError&) {
    throw InputError(FileLocation{file, lineno, 1}, "TUM time", "a time in seconds", "'" + t + "'");
  }
  s.X_WB = FromPositionQuaternion({v[0], v[1], v[2]}, Eigen::Quaterniond(v[6], v[3], v[4], v[5]));
  return s;
}

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f' || c == '\r'; }

// the common row (a time of digits with a point, then seven plain finite numbers) parsed with from_chars,
// which rounds exactly as the istream does; false for anything else (the slow path decides)
bool TumRowFast(const char* b, const char* e, TrajectorySample* s) {
  const auto skip = [&] {
    while (b < e && IsSpace(*b)) ++b;
  };
  skip();
  const char* t0 = b;
  while (b < e && !IsSpace(*b)) ++b;
  // time: digits '.' up to 9 digits, exactly as ParseSeconds reads them
  const char* p = t0;
  std::int64_t whole = 0, frac = 0;
  int whole_digits = 0, frac_digits = 0;
  for (; p < b && *p >= '0' && *p <= '9'; ++p, ++whole_digits) whole = whole * 10 + (*p - '0');
  if (p == b || *p != '.' || whole_digits == 0 || whole_digits > 12) return false;
  for (++p; p < b && *p >= '0' && *p <= '9' && frac_digits < 9; ++p, ++frac_digits) frac = frac * 10 + (*p - '0');
  if (p != b) return false;
  for (int d = frac_digits; d < 9; ++d) frac *= 10;
  double v[7];
  for (double& x : v) {
    skip();
    if (b == e || *b == '+') return false;
    const auto res = std::from_chars(b, e, x);
    if (res.ec != std::errc() || !std::isfinite(x) || (x != 0.0 && std::abs(x) < 2.2250738585072014e-308) ||
        (res.ptr < e && !IsSpace(*res.ptr)))
      return false;  // unusual (non-finite, subnormal, trailing text): the slow path decides
    b = res.ptr;
  }
  s->t_ns = whole * kNsPerSecond + frac;
  s->X_WB = FromPositionQuaternion({v[0], v[1], v[2]}, Eigen::Quaterniond(v[6], v[3], v[4], v[5]));
  return true;
}

}  // namespace

std::string TrajectoryToTum(const std::vector<TrajectorySample>& traj) {
  std::string out;
  out.reserve(traj.size() * 160);
  for (const auto& s : traj) {
    const Eigen::Quaterniond q = ToQuaternion(s.X_WB);
    out += FormatSeconds(s.t_ns);
    for (const double v : {s.X_WB[0], s.X_WB[1], s.X_WB[2], q.x(), q.y(), q.z(), q.w()}) {
      out += ' ';
      AppendDouble(&out, v);
    }
    out += '\n';
  }
  return out;
}

std::vector<TrajectorySample> TrajectoryFromTum(const std::string& text, const std::string& file) {
  std::vector<TrajectorySample> out;
  // rows split at '\n' as getline does; each row parsed fast, or the general way when unusual
  int lineno = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++lineno;
    const char* b = text.data() + pos;
    const char* e = text.data() + end;
    pos = end + 1;
    if (b == e || *b == '#') continue;
    TrajectorySample s;
    if (!TumRowFast(b, e, &s)) s = TumRowSlow(std::string(b, e), file, lineno);
    out.push_back(s);
  }
  return out;
}

std::string VelocitiesToCsv(const std::vector<TrajectorySample>& traj) {
  CsvWriter w(kVelHeader);
  for (const auto& s : traj) {
    w.Time(s.t_ns);
    for (int k = 0; k < 6; ++k) w.Num(s.nu_B[k]);
    w.EndRow();
  }
  return w.str();
}

// ---------------------------------------------------------------- binary pings

namespace {

constexpr char kPingMagic[8] = {'S', 'W', 'P', 'I', 'N', 'G', '1', '\0'};
constexpr char kTruthMagic[8] = {'S', 'W', 'P', 'T', 'R', 'U', '1', '\0'};

// little-endian reader (x86-64 and aarch64 are little-endian: bytes as they are in memory; the writer is
// sim::ByteSink)
class BinReader {
 public:
  BinReader(const std::string& bytes, const std::string& file) : b_(bytes), file_(file) {}
  template <class T>
  T Get() {
    T v;
    Need(sizeof(T));
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T>
  void GetArray(std::vector<T>* v, std::size_t n) {
    Need(n * sizeof(T));
    v->resize(n);
    std::memcpy(v->data(), b_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  void Expect(const char* magic) {
    Need(8);
    if (std::memcmp(b_.data(), magic, 8) != 0)
      throw InputError(FileLocation{file_}, "file header", std::string("magic '") + magic + "'", "something else");
    pos_ = 8;
  }
  bool AtEnd() const { return pos_ == b_.size(); }

 private:
  void Need(std::size_t n) const {
    if (pos_ + n > b_.size())
      throw InputError(FileLocation{file_}, "truncated binary stream at byte " + std::to_string(pos_));
  }
  const std::string& b_;
  const std::string& file_;
  std::size_t pos_ = 0;
};

void PutQuat(ByteSink& w, const Eigen::Quaterniond& q) {
  w.Put(q.w()), w.Put(q.x()), w.Put(q.y()), w.Put(q.z());
}
Eigen::Quaterniond GetQuat(BinReader& r) {
  const double qw = r.Get<double>(), qx = r.Get<double>(), qy = r.Get<double>(), qz = r.Get<double>();
  return Eigen::Quaterniond(qw, qx, qy, qz);
}

}  // namespace

namespace {
std::size_t PingsBinaryBytes(const std::vector<MbesPing>& pings) {
  std::size_t bytes = 8;
  for (const auto& p : pings) bytes += 8 + 8 + 4 + 4 + 3 * 8 + 4 * 8 + p.range_m.size() * (5 * 4 + 1);
  return bytes;
}
}  // namespace

void WritePingsBinary(const std::vector<MbesPing>& pings, ByteSink* sink) {
  ByteSink& w = *sink;
  w.Write(kPingMagic, 8);
  for (const auto& p : pings) {
    const auto n = static_cast<std::uint32_t>(p.range_m.size());
    SEATWIN_DEMAND(p.beam_angle_rad.size() == n && p.valid.size() == n && p.intensity_db.size() == n &&
                   p.sigma_range_m.size() == n && p.sigma_angle_rad.size() == n);
    w.Put(p.t_ns), w.Put(p.ping_index), w.Put(p.sweep_index), w.Put(n);
    for (int k = 0; k < 3; ++k) w.Put(p.p_BS_B[k]);
    PutQuat(w, p.q_BS);
    w.PutArray(p.beam_angle_rad), w.PutArray(p.range_m), w.PutArray(p.valid);
    w.PutArray(p.intensity_db), w.PutArray(p.sigma_range_m), w.PutArray(p.sigma_angle_rad);
  }
}

std::string PingsToBinary(const std::vector<MbesPing>& pings) {
  StringSink w;
  w.Reserve(PingsBinaryBytes(pings));  // the exact size up front (no regrowth of a large buffer)
  WritePingsBinary(pings, &w);
  return w.Take();
}

std::vector<MbesPing> PingsFromBinary(const std::string& bytes, const std::string& file) {
  BinReader r(bytes, file);
  r.Expect(kPingMagic);
  std::vector<MbesPing> out;
  while (!r.AtEnd()) {
    MbesPing p;
    p.t_ns = r.Get<TimeNs>();
    p.ping_index = r.Get<std::uint64_t>();
    p.sweep_index = r.Get<std::uint32_t>();
    const auto n = r.Get<std::uint32_t>();
    for (int k = 0; k < 3; ++k) p.p_BS_B[k] = r.Get<double>();
    p.q_BS = GetQuat(r);
    r.GetArray(&p.beam_angle_rad, n), r.GetArray(&p.range_m, n), r.GetArray(&p.valid, n);
    r.GetArray(&p.intensity_db, n), r.GetArray(&p.sigma_range_m, n), r.GetArray(&p.sigma_angle_rad, n);
    out.push_back(std::move(p));
  }
  return out;
}

void WritePingTruthsBinary(const std::vector<MbesPingTruth>& truths, ByteSink* sink) {
  ByteSink& w = *sink;
  w.Write(kTruthMagic, 8);
  for (const auto& t : truths) {
    const auto n = static_cast<std::uint32_t>(t.true_range_m.size());
    SEATWIN_DEMAND(t.hit_W.size() == n && t.object_id.size() == n);
    w.Put(t.t_ns), w.Put(t.ping_index), w.Put(n);
    for (int k = 0; k < 6; ++k) w.Put(t.X_WB[k]);
    for (int k = 0; k < 3; ++k) w.Put(t.p_BS_B[k]);
    PutQuat(w, t.q_BS);
    w.PutArray(t.true_range_m);
    for (const auto& h : t.hit_W) w.Put(h.x()), w.Put(h.y()), w.Put(h.z());
    w.PutArray(t.object_id);
  }
}

std::string PingTruthsToBinary(const std::vector<MbesPingTruth>& truths) {
  StringSink w;
  std::size_t bytes = 8;  // the exact size up front (no regrowth of a large buffer)
  for (const auto& t : truths) bytes += 8 + 8 + 4 + 6 * 8 + 3 * 8 + 4 * 8 + t.true_range_m.size() * (4 + 3 * 4 + 4);
  w.Reserve(bytes);
  WritePingTruthsBinary(truths, &w);
  return w.Take();
}

std::vector<MbesPingTruth> PingTruthsFromBinary(const std::string& bytes, const std::string& file) {
  BinReader r(bytes, file);
  r.Expect(kTruthMagic);
  std::vector<MbesPingTruth> out;
  while (!r.AtEnd()) {
    MbesPingTruth t;
    t.t_ns = r.Get<TimeNs>();
    t.ping_index = r.Get<std::uint64_t>();
    const auto n = r.Get<std::uint32_t>();
    for (int k = 0; k < 6; ++k) t.X_WB[k] = r.Get<double>();
    for (int k = 0; k < 3; ++k) t.p_BS_B[k] = r.Get<double>();
    t.q_BS = GetQuat(r);
    r.GetArray(&t.true_range_m, n);
    t.hit_W.resize(n);
    for (auto& h : t.hit_W) h.x() = r.Get<float>(), h.y() = r.Get<float>(), h.z() = r.Get<float>();
    r.GetArray(&t.object_id, n);
    out.push_back(std::move(t));
  }
  return out;
}

// ---------------------------------------------------------------- calibration

std::string NominalCalibrationToJson(const NominalCalibration& c) {
  json j;
  json mounts = json::object();
  for (const auto& [name, X] : c.X_BS) {
    mounts[name] = {{"translation_m", {X[0], X[1], X[2]}}, {"rpy_rad", {X[3], X[4], X[5]}}};
  }
  j["X_BS"] = mounts;
  j["assumed_sound_speed_mps"] = c.assumed_sound_speed_mps;
  j["initial_position_W_m"] = {c.initial_position_W_m.x(), c.initial_position_W_m.y(), c.initial_position_W_m.z()};
  j["initial_position_sigma_m"] = c.initial_position_sigma_m;
  j["noise"] = c.noise;
  return j.dump(2) + "\n";
}

NominalCalibration NominalCalibrationFromJson(const std::string& text, const std::string& file) {
  const json j = ParseJson(text, file);
  NominalCalibration c;
  if (!j.contains("X_BS") || !j["X_BS"].is_object())
    throw InputError(FileLocation{file}, "X_BS", "an object of mount poses", j.contains("X_BS") ? j["X_BS"].dump() : "nothing");
  for (const auto& [name, m] : j["X_BS"].items()) {
    try {
      const auto t = m.at("translation_m").get<std::vector<double>>();
      const auto r = m.at("rpy_rad").get<std::vector<double>>();
      if (t.size() != 3 || r.size() != 3) throw std::runtime_error("size");
      c.X_BS[name] = MakePose(t[0], t[1], t[2], r[0], r[1], r[2]);
    } catch (const std::exception&) {
      throw InputError(FileLocation{file}, "X_BS." + name, "{translation_m: [3], rpy_rad: [3]}", m.dump());
    }
  }
  c.assumed_sound_speed_mps = JsonGet<double>(j, "assumed_sound_speed_mps", file);
  const auto p0 = JsonGet<std::vector<double>>(j, "initial_position_W_m", file);
  if (p0.size() != 3) throw InputError(FileLocation{file}, "initial_position_W_m", "3 numbers", std::to_string(p0.size()));
  c.initial_position_W_m = {p0[0], p0[1], p0[2]};
  c.initial_position_sigma_m = JsonGet<double>(j, "initial_position_sigma_m", file);
  c.noise = JsonGet<std::map<std::string, std::map<std::string, double>>>(j, "noise", file);
  return c;
}

// ---------------------------------------------------------------- dataset

Dataset LoadDataset(const fs::path& run_dir) {
  const fs::path manifest_path = run_dir / "manifest.json";
  if (!fs::exists(manifest_path))
    throw InputError(FileLocation{run_dir.string()}, "not a seatwin run directory (no manifest.json)");
  const Manifest m = ManifestFromJson(ReadFile(manifest_path), manifest_path.string());
  if (!m.complete) throw InputError(FileLocation{manifest_path.string()}, "complete", "true", "false");
  Dataset d;
  const auto load = [&](const char* rel, auto parse) {
    const fs::path p = run_dir / rel;
    if (fs::exists(p)) parse(ReadFile(p), p.string());
  };
  load("calib/nominal.json", [&](const std::string& s, const std::string& f) { d.calib = NominalCalibrationFromJson(s, f); });
  load("sensors/dvl/dvl.csv", [&](const std::string& s, const std::string& f) { d.dvl = DvlFromCsv(s, f); });
  load("sensors/ahrs/ahrs.csv", [&](const std::string& s, const std::string& f) { d.ahrs = AhrsFromCsv(s, f); });
  load("sensors/depth/depth.csv", [&](const std::string& s, const std::string& f) { d.depth = DepthFromCsv(s, f); });
  load("sensors/usbl/usbl.csv", [&](const std::string& s, const std::string& f) { d.usbl = UsblFromCsv(s, f); });
  load("sensors/mbes/pings.bin", [&](const std::string& s, const std::string& f) { d.pings = PingsFromBinary(s, f); });
  return d;
}

}  // namespace seatwin::sim
