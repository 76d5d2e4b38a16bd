#include "sim/sensor_streams.h"

#include <cmath>
#include <cstring>

#include "sim/assert.h"
#include "sim/csv.h"
#include "sim/error.h"

namespace seatwin::sim {

namespace {

constexpr const char* kGpsHeader = "t_s,valid,x_W_m,y_W_m";
constexpr char kStripesMagic[8] = {'S', 'W', 'L', 'S', 'T', 'R', '1', '\0'};

// little-endian reads with a bounds check (the writer is sim::ByteSink); refusals name the byte, the record
// and the field (docs/dataset.md, "Rejected records")
class Reader {
 public:
  Reader(const std::string& bytes, const std::string& file) : b_(bytes), file_(file) {}
  template <class T>
  T Get(const char* key) {
    T v;
    Need(sizeof(T), key, "a " + std::to_string(sizeof(T)) + "-byte field");
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  // n finite floats (the count checked against the bytes left before anything is allocated)
  void GetFinite(std::vector<float>* v, std::size_t n, const char* key) {
    Need(n * sizeof(float), key, std::to_string(n) + " float32 values");
    v->resize(n);
    if (n > 0) std::memcpy(v->data(), b_.data() + pos_, n * sizeof(float));  // (data() of an empty vector: null)
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite((*v)[i]))
        Fail(pos_ + i * sizeof(float), std::string(key) + "[" + std::to_string(i) + "]", "a finite number",
             std::to_string((*v)[i]));
    pos_ += n * sizeof(float);
  }
  void Expect(const char* magic) {
    if (b_.size() < 8 || std::memcmp(b_.data(), magic, 8) != 0)
      throw InputError(FileLocation{file_}, "file header", std::string("magic '") + magic + "'", "something else");
    pos_ = 8;
  }
  void NextRecord() { start_ = pos_, ++record_; }
  bool AtEnd() const { return pos_ == b_.size(); }
  std::size_t start() const { return start_; }
  [[noreturn]] void Fail(std::size_t at, const std::string& key, const std::string& expected,
                         const std::string& found) const {
    throw InputError(FileLocation{file_}, "byte " + std::to_string(at) + " (record " + std::to_string(record_) +
                                              "): key '" + key + "': expected " + expected + ", found " + found);
  }

 private:
  void Need(std::size_t n, const char* key, const std::string& what) const {
    if (n > b_.size() - pos_)
      Fail(pos_, key, what + " before the end of the file",
           std::to_string(b_.size() - pos_) + " bytes (the file is truncated)");
  }
  const std::string& b_;
  const std::string& file_;
  std::size_t pos_ = 0, start_ = 0;
  std::size_t record_ = static_cast<std::size_t>(-1);
};

}  // namespace

std::string GpsToCsv(const std::vector<GpsFix>& fixes) {
  CsvWriter w(kGpsHeader);
  for (const auto& f : fixes) w.Time(f.t_ns).Int(f.valid).Num(f.p_W_xy.x()).Num(f.p_W_xy.y()).EndRow();
  return w.str();
}

std::vector<GpsFix> GpsFromCsv(const std::string& text, const std::string& file) {
  CsvReader r(text, kGpsHeader, file);
  std::vector<GpsFix> out;
  out.reserve(r.MaxRows());
  while (r.NextRow()) {
    GpsFix f;
    f.t_ns = r.Time();
    f.valid = r.Flag();
    for (int k = 0; k < 2; ++k) f.p_W_xy[k] = r.Num();
    out.push_back(f);
  }
  return out;
}

void WriteLaserStripesBinary(const std::vector<LaserStripes>& records, ByteSink* sink) {
  ByteSink& w = *sink;
  w.Write(kStripesMagic, 8);
  for (const auto& s : records) {
    const auto n = static_cast<std::uint32_t>(s.u_px.size());
    SEATWIN_DEMAND(s.v_px.size() == n && s.intensity_dn.size() == n);
    w.Put(s.t_ns), w.Put(s.image_index), w.Put(s.scan_index), w.Put(s.step), w.Put(n);
    w.PutArray(s.u_px), w.PutArray(s.v_px), w.PutArray(s.intensity_dn);
  }
}

std::string LaserStripesToBinary(const std::vector<LaserStripes>& records) {
  StringSink w;
  WriteLaserStripesBinary(records, &w);
  return w.Take();
}

std::vector<LaserStripes> LaserStripesFromBinary(const std::string& bytes, const std::string& file) {
  Reader r(bytes, file);
  r.Expect(kStripesMagic);
  std::vector<LaserStripes> out;
  while (!r.AtEnd()) {
    r.NextRecord();
    LaserStripes s;
    s.t_ns = r.Get<TimeNs>("t_ns");
    s.image_index = r.Get<std::uint64_t>("image_index");
    s.scan_index = r.Get<std::uint32_t>("scan_index");
    s.step = r.Get<std::int32_t>("step");
    const auto n = r.Get<std::uint32_t>("n");
    r.GetFinite(&s.u_px, n, "u_px"), r.GetFinite(&s.v_px, n, "v_px"), r.GetFinite(&s.intensity_dn, n, "intensity_dn");
    // one record per image, in order
    if (!out.empty() && !(s.t_ns > out.back().t_ns))
      r.Fail(r.start(), "t_ns", "a time later than the previous record's " + std::to_string(out.back().t_ns),
             std::to_string(s.t_ns));
    if (!out.empty() && !(s.image_index > out.back().image_index))
      r.Fail(r.start() + 8, "image_index", "more than the previous record's " + std::to_string(out.back().image_index),
             std::to_string(s.image_index));
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace seatwin::sim
