#include "sim/dataset.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <system_error>

#include "sim/assert.h"
#include "sim/byte_sink.h"
#include "sim/csv.h"
#include "sim/error.h"
#include "sim/json_input.h"

namespace seatwin::sim {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
// how far from 1 a stored quaternion's norm may be (it is normalised where used; more is a garbled value)
constexpr double kQuaternionNormTolerance = 0.1;
}  // namespace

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
  // (negated unsigned: −INT64_MIN is not an int64)
  const std::uint64_t a = neg ? 0 - static_cast<std::uint64_t>(t_ns) : static_cast<std::uint64_t>(t_ns);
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
  constexpr std::int64_t kMaxWholeSeconds = std::numeric_limits<TimeNs>::max() / kNsPerSecond - 1;
  for (; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i, any = true) {
    whole = whole * 10 + (text[i] - '0');
    if (whole > kMaxWholeSeconds)  // (no signed overflow: TimeNs holds ±292 years)
      throw InputError(FileLocation{}, "", "a time in seconds within ±292 years", "'" + text + "'");
  }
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

Manifest ManifestFromJson(const std::string& text, const std::string& file) {
  const json j = ParseJsonOnce(text, file);
  Manifest m;
  m.seatwin_version = JsonGet<std::string>(j, "seatwin_version", file);
  m.source_revision = JsonGet<std::string>(j, "source_revision", file);
  m.random_seed = JsonGet<std::uint64_t>(j, "random_seed", file);
  m.scenario_name = JsonGet<std::string>(j, "scenario_name", file);
  m.streams = JsonGet<std::vector<std::string>>(j, "streams", file);
  m.warnings = JsonGet<std::map<std::string, std::int64_t>>(j, "warnings", file);
  m.complete = JsonGet<bool>(j, "complete", file);
  m.created_utc = JsonGet<std::string>(j, "created_utc", file);
  for (const std::string& s : m.streams) {
    const fs::path p(s);
    bool inside = !s.empty() && p.is_relative();
    for (const auto& part : p) inside = inside && part != "..";
    if (!inside)
      throw InputError(LocateJson(text, {"streams", s}, file), "streams", "paths relative to the run, inside it",
                       "'" + s + "'");
  }
  return m;
}

// ---------------------------------------------------------------- CSV

namespace {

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
  CsvReader r(text, kDvlHeader, file);
  std::vector<DvlSample> out;
  out.reserve(r.MaxRows());
  while (r.NextRow()) {
    DvlSample s;
    s.t_ns = r.Time();
    s.valid = r.Flag();
    s.three_beam = r.Flag();
    s.v_S.x() = r.Num(), s.v_S.y() = r.Num(), s.v_S.z() = r.Num();
    s.altitude_m = r.Num();
    for (auto& v : s.beam_range_m) v = static_cast<float>(r.Num());
    for (auto& v : s.beam_velocity_mps) v = static_cast<float>(r.Num());
    for (auto& v : s.beam_valid) v = r.Flag() ? 1 : 0;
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
  CsvReader r(text, kAhrsHeader, file);
  std::vector<AhrsSample> out;
  out.reserve(r.MaxRows());
  while (r.NextRow()) {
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
  CsvReader r(text, kDepthHeader, file);
  std::vector<DepthSample> out;
  out.reserve(r.MaxRows());
  while (r.NextRow()) {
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
  CsvReader r(text, kUsblHeader, file);
  std::vector<UsblFix> out;
  out.reserve(r.MaxRows());
  while (r.NextRow()) {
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

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f' || c == '\r'; }

// a TUM row as read: t and x y z qx qy qz qw
struct TumRow {
  TimeNs t_ns = 0;
  double v[7] = {};
};

constexpr const char* kTumColumns[8] = {"t_s", "x_m", "y_m", "z_m", "qx", "qy", "qz", "qw"};

// one TUM row the slow, general way (strtod, which is what the istream uses), each field located: its
// time, seven finite numbers; more fields are ignored
TumRow TumRowSlow(const std::string& line, const std::string& file, int lineno) {
  std::size_t at = 0;
  double v[7];
  TimeNs t_ns = 0;
  for (int k = 0; k < 8; ++k) {
    while (at < line.size() && IsSpace(line[at])) ++at;
    const std::size_t start = at;
    while (at < line.size() && !IsSpace(line[at])) ++at;
    const FileLocation where{file, lineno, static_cast<int>(start) + 1};
    const std::string f = line.substr(start, at - start);
    if (f.empty()) throw InputError(where, kTumColumns[k], "8 fields 't x y z qx qy qz qw'", std::to_string(k));
    if (k == 0) {
      try {
        t_ns = ParseSeconds(f);
      } catch (const InputError&) {
        throw InputError(where, kTumColumns[0], "a time in seconds (up to 9 decimals)", "'" + f + "'");
      }
      continue;
    }
    char* end = nullptr;
    v[k - 1] = std::strtod(f.c_str(), &end);
    if (end != f.c_str() + f.size()) throw InputError(where, kTumColumns[k], "a number", "'" + f + "'");
    if (!std::isfinite(v[k - 1])) throw InputError(where, kTumColumns[k], "a finite number", "'" + f + "'");
  }
  TumRow row;
  row.t_ns = t_ns;
  std::copy(v, v + 7, row.v);
  return row;
}

// the common row (a time of digits with a point, then seven plain finite numbers) parsed with from_chars,
// which rounds exactly as the istream does; false for anything else (the slow path decides)
bool TumRowFast(const char* b, const char* e, TumRow* row) {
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
  for (; p < b && *p >= '0' && *p <= '9'; ++p) {
    if (++whole_digits > 9) return false;  // (before the product: 10+ digits overflow int64)
    whole = whole * 10 + (*p - '0');
  }
  if (p == b || *p != '.' || whole_digits == 0) return false;
  for (++p; p < b && *p >= '0' && *p <= '9' && frac_digits < 9; ++p, ++frac_digits) frac = frac * 10 + (*p - '0');
  if (p != b) return false;
  for (int d = frac_digits; d < 9; ++d) frac *= 10;
  for (double& x : row->v) {
    skip();
    if (b == e || *b == '+') return false;
    const auto res = std::from_chars(b, e, x);
    if (res.ec != std::errc() || !std::isfinite(x) || (x != 0.0 && std::abs(x) < 2.2250738585072014e-308) ||
        (res.ptr < e && !IsSpace(*res.ptr)))
      return false;  // unusual (non-finite, subnormal, trailing text): the slow path decides
    b = res.ptr;
  }
  row->t_ns = whole * kNsPerSecond + frac;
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
  // rows split at '\n' as getline does; each row parsed fast, or the general way when unusual; then checked:
  // time stamps increase, quaternions are unit (a row that fails is a located InputError)
  int lineno = 0, prev_line = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++lineno;
    const char* b = text.data() + pos;
    const char* e = text.data() + end;
    pos = end + 1;
    if (b == e || *b == '#') continue;
    TumRow row;
    if (!TumRowFast(b, e, &row)) row = TumRowSlow(std::string(b, e), file, lineno);
    const auto col = [&] { return static_cast<int>(std::find_if(b, e, [](char c) { return !IsSpace(c); }) - b) + 1; };
    if (!out.empty() && row.t_ns <= out.back().t_ns) {
      const bool same = row.t_ns == out.back().t_ns;
      const std::string prev = "a time later than line " + std::to_string(prev_line) + "'s " +
                               FormatSeconds(out.back().t_ns);
      throw InputError(FileLocation{file, lineno, col()}, "t_s", same ? prev : prev + " (time stamps must increase)",
                       same ? "the same time again (a duplicated record)" : FormatSeconds(row.t_ns));
    }
    const double* v = row.v;
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (!(std::abs(q.norm() - 1.0) <= kQuaternionNormTolerance))
      throw InputError(FileLocation{file, lineno, col()}, "qx qy qz qw", "a unit quaternion (norm 1 ± 0.1)",
                       "norm " + FormatDouble(q.norm()));
    TrajectorySample s;
    s.t_ns = row.t_ns;
    s.X_WB = FromPositionQuaternion({v[0], v[1], v[2]}, q);
    out.push_back(s);
    prev_line = lineno;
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
// sim::ByteSink), record by record: a refusal names the byte offset, the record and the field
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
    if (n > 0) std::memcpy(v->data(), b_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  void Expect(const char* magic) {
    if (b_.size() < 8 || std::memcmp(b_.data(), magic, 8) != 0)
      throw InputError(FileLocation{file_}, "file header", std::string("magic '") + magic + "'", "something else");
    pos_ = 8;
  }
  bool AtEnd() const { return pos_ == b_.size(); }
  /// Starts the next record, whose fixed part (`fixed_bytes`) must be there.
  void BeginRecord(std::size_t fixed_bytes) {
    start_ = pos_;
    record_ = count_++;
    Need(fixed_bytes);
  }
  /// The record's variable part, n items of `item_bytes` after the fixed part, must be there: checked
  /// before anything is allocated (a garbled count cannot ask for more memory than the file holds).
  void NeedItems(std::uint64_t n, std::size_t item_bytes, std::size_t count_offset) const {
    if (n > (b_.size() - pos_) / item_bytes)
      Fail(start_ + count_offset, "n",
           std::to_string(n) + " items of " + std::to_string(item_bytes) + " bytes before the end of the file",
           std::to_string(b_.size() - pos_) + " bytes (the file is truncated, or the count is garbled)");
  }
  /// Refuses field `key` of the current record, at byte offset `at` of the file.
  [[noreturn]] void Fail(std::size_t at, const std::string& key, const std::string& expected,
                         const std::string& found) const {
    throw InputError(FileLocation{file_}, "byte " + std::to_string(at) + " (record " + std::to_string(record_) +
                                              "): key '" + key + "': expected " + expected + ", found " + found);
  }
  std::size_t start() const { return start_; }

 private:
  void Need(std::size_t n) const {
    if (n > b_.size() - pos_)
      Fail(pos_, "record", std::to_string(n) + " more bytes",
           std::to_string(b_.size() - pos_) + " before the end of the file (the file is truncated)");
  }
  const std::string& b_;
  const std::string& file_;
  std::size_t pos_ = 0;
  std::size_t start_ = 0, record_ = 0, count_ = 0;
};

// the checks shared by both ping streams: time stamps and ping indices increase, finite poses, unit quaternions
void CheckRecordOrder(const BinReader& r, TimeNs t_ns, std::uint64_t ping_index, const TimeNs* prev_t,
                      const std::uint64_t* prev_index) {
  if (prev_t && t_ns <= *prev_t) {
    const bool same = t_ns == *prev_t;
    const std::string prev = "a time later than the previous record's " + FormatSeconds(*prev_t) + " s";
    r.Fail(r.start(), "t_ns", same ? prev : prev + " (time stamps must increase)",
           same ? "the same time again (a duplicated record)" : FormatSeconds(t_ns) + " s");
  }
  if (prev_index && ping_index <= *prev_index)
    r.Fail(r.start() + 8, "ping_index", "an index above the previous record's " + std::to_string(*prev_index),
           std::to_string(ping_index) + (ping_index == *prev_index ? " again (a duplicated record)" : ""));
}
template <class V>
void CheckFinite(const BinReader& r, const V& v, int n, std::size_t at, const char* key) {
  for (int k = 0; k < n; ++k)
    if (!std::isfinite(v[k]))
      r.Fail(at + 8 * k, std::string(key) + "[" + std::to_string(k) + "]", "a finite number", FormatDouble(v[k]));
}
void CheckQuaternion(const BinReader& r, const Eigen::Quaterniond& q, std::size_t at) {
  const Eigen::Vector4d wxyz(q.w(), q.x(), q.y(), q.z());
  CheckFinite(r, wxyz, 4, at, "q_BS");
  if (!(std::abs(wxyz.norm() - 1.0) <= kQuaternionNormTolerance))
    r.Fail(at, "q_BS", "a unit quaternion (norm 1 ± 0.1)", "norm " + FormatDouble(wxyz.norm()));
}

void PutQuat(ByteSink& w, const Eigen::Quaterniond& q) { w.Put(q.w()), w.Put(q.x()), w.Put(q.y()), w.Put(q.z()); }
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

namespace {
// a ping's beams: flags 0/1, finite angles; a valid beam's range, level and σ's finite, range and σ's ≥ 0
// (what an invalid beam carries besides its angle is not read: docs/dataset.md, "Rejected records")
void CheckBeams(const BinReader& r, const MbesPing& p) {
  const std::size_t n = p.beam_count(), at = r.start() + 80;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t angle_at = at + 4 * i, range_at = at + 4 * n + 4 * i, valid_at = at + 8 * n + i;
    const std::size_t level_at = at + 9 * n + 4 * i, sr_at = at + 13 * n + 4 * i, sa_at = at + 17 * n + 4 * i;
    const auto idx = [&](const char* key) { return std::string(key) + "[" + std::to_string(i) + "]"; };
    if (p.valid[i] > 1) r.Fail(valid_at, idx("valid"), "0 or 1", std::to_string(p.valid[i]));
    if (!std::isfinite(p.beam_angle_rad[i]))
      r.Fail(angle_at, idx("beam_angle_rad"), "a finite number", FormatDouble(p.beam_angle_rad[i]));
    if (!p.valid[i]) continue;
    const std::pair<std::size_t, const char*> fields[4] = {
        {range_at, "range_m"}, {level_at, "intensity_db"}, {sr_at, "sigma_range_m"}, {sa_at, "sigma_angle_rad"}};
    const float values[4] = {p.range_m[i], p.intensity_db[i], p.sigma_range_m[i], p.sigma_angle_rad[i]};
    for (int k = 0; k < 4; ++k) {
      if (!std::isfinite(values[k]))
        r.Fail(fields[k].first, idx(fields[k].second), "a finite number (the beam is valid)", FormatDouble(values[k]));
      if (k != 1 && values[k] < 0.0f)
        r.Fail(fields[k].first, idx(fields[k].second), "a value >= 0", FormatDouble(values[k]));
    }
  }
}
}  // namespace

std::vector<MbesPing> PingsFromBinary(const std::string& bytes, const std::string& file) {
  BinReader r(bytes, file);
  r.Expect(kPingMagic);
  std::vector<MbesPing> out;
  while (!r.AtEnd()) {
    r.BeginRecord(80);
    MbesPing p;
    p.t_ns = r.Get<TimeNs>();
    p.ping_index = r.Get<std::uint64_t>();
    p.sweep_index = r.Get<std::uint32_t>();
    const auto n = r.Get<std::uint32_t>();
    for (int k = 0; k < 3; ++k) p.p_BS_B[k] = r.Get<double>();
    p.q_BS = GetQuat(r);
    r.NeedItems(n, 5 * 4 + 1, 20);
    r.GetArray(&p.beam_angle_rad, n), r.GetArray(&p.range_m, n), r.GetArray(&p.valid, n);
    r.GetArray(&p.intensity_db, n), r.GetArray(&p.sigma_range_m, n), r.GetArray(&p.sigma_angle_rad, n);
    CheckRecordOrder(r, p.t_ns, p.ping_index, out.empty() ? nullptr : &out.back().t_ns,
                     out.empty() ? nullptr : &out.back().ping_index);
    CheckFinite(r, p.p_BS_B, 3, r.start() + 24, "p_BS_B");
    CheckQuaternion(r, p.q_BS, r.start() + 48);
    CheckBeams(r, p);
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
    r.BeginRecord(124);
    MbesPingTruth t;
    t.t_ns = r.Get<TimeNs>();
    t.ping_index = r.Get<std::uint64_t>();
    const auto n = r.Get<std::uint32_t>();
    for (int k = 0; k < 6; ++k) t.X_WB[k] = r.Get<double>();
    for (int k = 0; k < 3; ++k) t.p_BS_B[k] = r.Get<double>();
    t.q_BS = GetQuat(r);
    r.NeedItems(n, 4 + 3 * 4 + 4, 16);
    r.GetArray(&t.true_range_m, n);
    t.hit_W.resize(n);
    for (auto& h : t.hit_W) h.x() = r.Get<float>(), h.y() = r.Get<float>(), h.z() = r.Get<float>();
    r.GetArray(&t.object_id, n);
    CheckRecordOrder(r, t.t_ns, t.ping_index, out.empty() ? nullptr : &out.back().t_ns,
                     out.empty() ? nullptr : &out.back().ping_index);
    CheckFinite(r, t.X_WB, 6, r.start() + 20, "X_WB");
    CheckFinite(r, t.p_BS_B, 3, r.start() + 68, "p_BS_B");
    CheckQuaternion(r, t.q_BS, r.start() + 92);
    const std::size_t at = r.start() + 124;
    for (std::size_t i = 0; i < n; ++i) {
      const auto idx = [&](const char* key) { return std::string(key) + "[" + std::to_string(i) + "]"; };
      if (!std::isfinite(t.true_range_m[i]))
        r.Fail(at + 4 * i, idx("true_range_m"), "a finite number", FormatDouble(t.true_range_m[i]));
      if (!t.hit_W[i].allFinite()) r.Fail(at + 4 * n + 12 * i, idx("hit_W"), "finite numbers", "a non-finite value");
      if (t.object_id[i] < -1)
        r.Fail(at + 16 * n + 4 * i, idx("object_id"), "an id >= -1", std::to_string(t.object_id[i]));
    }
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
  const json j = ParseJsonOnce(text, file);
  NominalCalibration c;
  if (!j.contains("X_BS") || !j.at("X_BS").is_object())
    throw InputError(FileLocation{file}, "X_BS", "an object of mount poses",
                     j.contains("X_BS") ? j.at("X_BS").dump() : "nothing");
  // every number finite (a σ also ≥ 0): a belief that cannot poison an estimator
  const auto finite = [&](double v, std::initializer_list<std::string> path, const std::string& key) {
    if (!std::isfinite(v)) throw InputError(LocateJson(text, path, file), key, "a finite number", FormatDouble(v));
    return v;
  };
  for (const auto& [name, m] : j.at("X_BS").items()) {
    std::vector<double> t, r;
    try {
      t = m.at("translation_m").get<std::vector<double>>();
      r = m.at("rpy_rad").get<std::vector<double>>();
    } catch (const std::exception&) {
    }
    if (t.size() != 3 || r.size() != 3)
      throw InputError(LocateJson(text, {"X_BS", name}, file), "X_BS." + name, "{translation_m: [3], rpy_rad: [3]}",
                       m.dump());
    for (double v : {t[0], t[1], t[2], r[0], r[1], r[2]}) finite(v, {"X_BS", name}, "X_BS." + name);
    c.X_BS[name] = MakePose(t[0], t[1], t[2], r[0], r[1], r[2]);
  }
  c.assumed_sound_speed_mps = JsonGet<double>(j, "assumed_sound_speed_mps", file);
  if (!(c.assumed_sound_speed_mps > 0.0 && std::isfinite(c.assumed_sound_speed_mps)))
    throw InputError(LocateJson(text, {"assumed_sound_speed_mps"}, file), "assumed_sound_speed_mps",
                     "a finite speed > 0", FormatDouble(c.assumed_sound_speed_mps));
  const auto p0 = JsonGet<std::vector<double>>(j, "initial_position_W_m", file);
  if (p0.size() != 3)
    throw InputError(FileLocation{file}, "initial_position_W_m", "3 numbers", std::to_string(p0.size()));
  for (double v : p0) finite(v, {"initial_position_W_m"}, "initial_position_W_m");
  c.initial_position_W_m = {p0[0], p0[1], p0[2]};
  c.initial_position_sigma_m = JsonGet<double>(j, "initial_position_sigma_m", file);
  if (!(finite(c.initial_position_sigma_m, {"initial_position_sigma_m"}, "initial_position_sigma_m") >= 0.0))
    throw InputError(LocateJson(text, {"initial_position_sigma_m"}, file), "initial_position_sigma_m", "a σ >= 0",
                     FormatDouble(c.initial_position_sigma_m));
  c.noise = JsonGet<std::map<std::string, std::map<std::string, double>>>(j, "noise", file);
  for (const auto& [sensor, figures] : c.noise)
    for (const auto& [key, v] : figures) finite(v, {"noise", sensor, key}, "noise." + sensor + "." + key);
  return c;
}

// ---------------------------------------------------------------- dataset

Dataset LoadDataset(const fs::path& run_dir) {
  const fs::path manifest_path = run_dir / "manifest.json";
  if (!fs::exists(manifest_path))
    throw InputError(FileLocation{run_dir.string()}, "not a seatwin run directory (no manifest.json)");
  const std::string manifest_text = ReadFile(manifest_path);
  const std::string mfile = manifest_path.string();
  const Manifest m = ManifestFromJson(manifest_text, mfile);
  if (!m.complete)
    throw InputError(LocateJson(manifest_text, {"complete"}, mfile), "complete", "true (a finished run)",
                     "false (the run was interrupted or is still being written)");
  // what the manifest lists of what is read here must be there (a missing stream would silently leave its
  // records out); what is not read (truth/, est/, report/) may be gone: a dataset shared without its truth
  Dataset d;
  const auto load = [&](const std::string& rel, auto parse) {
    const fs::path p = run_dir / rel;
    std::error_code ec;
    if (std::find(m.streams.begin(), m.streams.end(), rel) != m.streams.end() && !fs::is_regular_file(p, ec))
      throw InputError(LocateJson(manifest_text, {"streams", rel}, mfile), "streams",
                       "the listed file '" + rel + "' in the run",
                       fs::exists(p, ec) ? "something other than a file" : "no such file (the run is incomplete)");
    if (fs::exists(p)) parse(ReadFile(p), p.string());
  };
  load("calib/nominal.json",
       [&](const std::string& s, const std::string& f) { d.calib = NominalCalibrationFromJson(s, f); });
  load("sensors/dvl/dvl.csv", [&](const std::string& s, const std::string& f) { d.dvl = DvlFromCsv(s, f); });
  load("sensors/ahrs/ahrs.csv", [&](const std::string& s, const std::string& f) { d.ahrs = AhrsFromCsv(s, f); });
  load("sensors/depth/depth.csv", [&](const std::string& s, const std::string& f) { d.depth = DepthFromCsv(s, f); });
  load("sensors/usbl/usbl.csv", [&](const std::string& s, const std::string& f) { d.usbl = UsblFromCsv(s, f); });
  load("sensors/mbes/pings.bin", [&](const std::string& s, const std::string& f) { d.pings = PingsFromBinary(s, f); });
  return d;
}

}  // namespace seatwin::sim
