#include "mcap/laser_scans.h"

#include <algorithm>
#include <array>

#include "mcap/ros2_messages.h"
#include "sim/dataset.h"
#include "sim/error.h"

namespace seatwin::mcap {

namespace fs = std::filesystem;

const std::vector<std::string>& LaserScanFloatColumns() {
  static const std::vector<std::string> names = {"x",      "y",      "z",      "u_px",   "v_px",   "intensity_dn",
                                                 "cov_xx", "cov_xy", "cov_xz", "cov_yy", "cov_yz", "cov_zz"};
  return names;
}

const std::vector<std::string>& LaserScanIntColumns() {
  static const std::vector<std::string> names = {"image", "step"};
  return names;
}

namespace {

// scan_NNNNNN.ply → NNNNNN (six or more digits)
bool ScanIndexOf(const fs::path& file, std::uint32_t* index) {
  const std::string name = file.filename().string();
  if (name.size() < 15 || name.rfind("scan_", 0) != 0 || name.substr(name.size() - 4) != ".ply") return false;
  const std::string digits = name.substr(5, name.size() - 9);
  if (digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  *index = static_cast<std::uint32_t>(std::stoul(digits));
  return true;
}

}  // namespace

LaserScanCloud ReadLaserScanPly(const fs::path& file) {
  LaserScanCloud scan;
  if (!ScanIndexOf(file, &scan.scan_index))
    throw sim::InputError(sim::FileLocation{file.string()}, "file name", "scan_NNNNNN.ply", file.filename().string());
  scan.table = sim::PlyFromBinary(sim::ReadFile(file), file.string());
  const auto type_of = [&](const std::string& name) -> std::string {
    if (scan.table.Float(name)) return "a float32 column";
    if (scan.table.Int(name)) return "an int32 column";
    if (scan.table.Double(name)) return "a float64 column";
    return "no such column";
  };
  for (const auto& name : LaserScanFloatColumns())
    if (!scan.table.Float(name))
      throw sim::InputError(sim::FileLocation{file.string()}, "column '" + name + "'", "a float32 column",
                            type_of(name));
  for (const auto& name : LaserScanIntColumns())
    if (!scan.table.Int(name))
      throw sim::InputError(sim::FileLocation{file.string()}, "column '" + name + "'", "an int32 column",
                            type_of(name));
  return scan;
}

std::vector<fs::path> LaserScanFiles(const fs::path& scans_dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(scans_dir)) return files;
  for (const auto& entry : fs::directory_iterator(scans_dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("scan_", 0) == 0 && entry.path().extension() == ".ply") files.push_back(entry.path());
  }
  // scan order (zero-padded names: the shorter name first, then by text)
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    const std::string x = a.filename().string(), y = b.filename().string();
    return x.size() != y.size() ? x.size() < y.size() : x < y;
  });
  return files;
}

std::string ScanCloud(const LaserScanCloud& scan, sim::TimeNs t0_ns,
                      const std::map<std::int64_t, sim::TimeNs>& image_time_ns, const std::string& file) {
  using enum ros2::FieldType;
  std::vector<ros2::CloudField> fields;
  for (const auto& name : LaserScanFloatColumns()) fields.push_back({name});
  for (const auto& name : LaserScanIntColumns()) fields.push_back({name, kInt32});
  fields.push_back({"time"});
  std::array<const std::vector<float>*, 12> f{};
  for (std::size_t k = 0; k < f.size(); ++k) f[k] = scan.table.Float(LaserScanFloatColumns()[k]);
  const std::vector<std::int32_t>& image = *scan.table.Int("image");
  const std::vector<std::int32_t>& step = *scan.table.Int("step");
  ros2::CloudPoints cloud(std::move(fields));
  cloud.Reserve(image.size());
  std::array<double, 15> values{};
  for (std::size_t i = 0; i < image.size(); ++i) {
    const auto t = image_time_ns.find(image[i]);
    if (t == image_time_ns.end() || t->second < t0_ns)
      throw sim::InputError(sim::FileLocation{file}, "row " + std::to_string(i) + ", column 'image'",
                            "an image_index of scan " + std::to_string(scan.scan_index) + " in stripes.bin",
                            std::to_string(image[i]));
    for (std::size_t k = 0; k < f.size(); ++k) values[k] = (*f[k])[i];
    values[12] = image[i];
    values[13] = step[i];
    values[14] = static_cast<double>(t->second - t0_ns) * 1e-9;
    cloud.Add(values);
  }
  return cloud.Message({t0_ns, "laser_scanner"});
}

LaserScanStream::LaserScanStream(const fs::path& scans_dir, const fs::path& stripes)
    : files_(LaserScanFiles(scans_dir)), stripes_(stripes) {}

bool LaserScanStream::Next() {
  if (next_file_ == files_.size()) return false;
  const fs::path& file = files_[next_file_++];
  scan_ = ReadLaserScanPly(file);
  const auto advance = [&] {
    have_record_ = stripes_.Next();
    stripes_done_ = !have_record_;
  };
  if (!have_record_ && !stripes_done_) advance();
  while (have_record_ && stripes_.Current().scan_index < scan_.scan_index) advance();
  if (!have_record_ || stripes_.Current().scan_index != scan_.scan_index)
    throw sim::InputError(sim::FileLocation{file.string()}, "scan index " + std::to_string(scan_.scan_index),
                          "its images in sensors/laser_scanner/stripes.bin", "no record of that scan");
  t0_ns_ = stripes_.Current().t_ns;
  image_time_ns_.clear();
  for (; have_record_ && stripes_.Current().scan_index == scan_.scan_index; advance())
    image_time_ns_[static_cast<std::int64_t>(stripes_.Current().image_index)] = stripes_.Current().t_ns;
  return true;
}

std::string LaserScanStream::Message() const {
  return ScanCloud(scan_, t0_ns_, image_time_ns_, files_[next_file_ - 1].string());
}

}  // namespace seatwin::mcap
