#include "sim/sensor_streams.h"

#include <cstring>

#include "sim/assert.h"
#include "sim/csv.h"
#include "sim/error.h"

namespace seatwin::sim {

namespace {

constexpr const char* kGpsHeader = "t_s,valid,x_W_m,y_W_m";
constexpr char kStripesMagic[8] = {'S', 'W', 'L', 'S', 'T', 'R', '1', '\0'};

// little-endian reads with a bounds check (the writer is sim::ByteSink)
class Reader {
 public:
  Reader(const std::string& bytes, const std::string& file) : b_(bytes), file_(file) {}
  template <class T>
  T Get() {
    T v;
    Need(sizeof(T));
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  void GetArray(std::vector<float>* v, std::size_t n) {
    Need(n * sizeof(float));
    v->resize(n);
    std::memcpy(v->data(), b_.data() + pos_, n * sizeof(float));
    pos_ += n * sizeof(float);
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
    if (n > b_.size() - pos_)
      throw InputError(FileLocation{file_}, "truncated binary stream at byte " + std::to_string(pos_));
  }
  const std::string& b_;
  const std::string& file_;
  std::size_t pos_ = 0;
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
    LaserStripes s;
    s.t_ns = r.Get<TimeNs>();
    s.image_index = r.Get<std::uint64_t>();
    s.scan_index = r.Get<std::uint32_t>();
    s.step = r.Get<std::int32_t>();
    const auto n = r.Get<std::uint32_t>();
    r.GetArray(&s.u_px, n), r.GetArray(&s.v_px, n), r.GetArray(&s.intensity_dn, n);
    out.push_back(std::move(s));
  }
  return out;
}

void AppendToDataset(const RecordList& records, Dataset* data) {
  const auto append = [](auto* to, const auto& from) { to->insert(to->end(), from.begin(), from.end()); };
  if (const auto* l = std::get_if<std::vector<AhrsSample>>(&records)) append(&data->ahrs, *l);
  if (const auto* l = std::get_if<std::vector<DepthSample>>(&records)) append(&data->depth, *l);
  if (const auto* l = std::get_if<std::vector<DvlSample>>(&records)) append(&data->dvl, *l);
  if (const auto* l = std::get_if<std::vector<UsblFix>>(&records)) append(&data->usbl, *l);
  if (const auto* l = std::get_if<std::vector<MbesPing>>(&records)) append(&data->pings, *l);
}

}  // namespace seatwin::sim
