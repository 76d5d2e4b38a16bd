#include "mcap/import.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "mcap/cdr.h"
#include "mcap/export.h"
#include "mcap/reader.h"
#include "mcap/ros2_messages.h"
#include "sim/dataset.h"
#include "sim/error.h"
#include "sim/pose.h"
#include "sim/run_directory.h"
#include "sim/sensor_streams.h"

namespace seatwin::mcap {

namespace {

namespace fs = std::filesystem;

// gps.geodetic_origin: [LAT, LON] or [LAT, LON, ALT] (deg, deg, m), finite
GeodeticOrigin GeodeticOriginOf(const YAML::Node& o, const std::string& file) {
  const auto fail = [&](const std::string& found) {
    throw sim::InputError(sim::FileLocation{file, o.Mark().line + 1, o.Mark().column + 1}, "gps.geodetic_origin",
                          "[LAT, LON] or [LAT, LON, ALT] (deg, deg, m)", found);
  };
  if (!o.IsSequence() || o.size() < 2 || o.size() > 3) fail("another node");
  double v[3] = {0.0, 0.0, 0.0};
  for (std::size_t k = 0; k < o.size(); ++k) {
    try {
      v[k] = o[k].as<double>();
    } catch (const YAML::Exception&) {
      fail("'" + o[k].as<std::string>("") + "'");
    }
    if (!std::isfinite(v[k])) fail("a number that is not finite");
  }
  return {v[0], v[1], v[2]};
}

}  // namespace

TopicMap LoadTopicMap(const std::string& text, const std::string& file) {
  TopicMap m;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw sim::InputError(sim::FileLocation{file, e.mark.line + 1, e.mark.column + 1}, e.msg);
  }
  auto get = [&](const char* section, const char* key, std::string* into) {
    const YAML::Node s = root[section];
    if (!s) return;
    if (!s.IsMap()) throw sim::InputError(sim::FileLocation{file}, section, "a map", "another node");
    if (s[key]) *into = s[key].as<std::string>();
  };
  get("dvl", "topic", &m.dvl), get("dvl", "beams", &m.dvl_beams);
  get("ahrs", "topic", &m.ahrs), get("ahrs", "rpy", &m.ahrs_rpy);
  get("depth", "topic", &m.depth), get("depth", "depth_m", &m.depth_m);
  get("usbl", "topic", &m.usbl), get("usbl", "polar", &m.usbl_polar);
  get("mbes", "topic", &m.mbes);
  get("gps", "topic", &m.gps);
  get("laser", "topic", &m.laser), get("laser", "description", &m.laser_description);
  if (const YAML::Node gps = root["gps"]; gps && gps["geodetic_origin"])
    m.origin = GeodeticOriginOf(gps["geodetic_origin"], file);
  get("tf", "dynamic", &m.tf), get("tf", "static", &m.tf_static), get("tf", "base", &m.base);
  get("calib", "attachment", &m.calib_attachment);
  for (const char* sensor : {"dvl", "ahrs", "depth", "usbl", "mbes", "gps", "laser"}) {
    const std::string name = std::string(sensor) == "laser" ? "laser_scanner" : sensor;  // (its sensor name)
    std::string frame = name;
    get(sensor, "frame", &frame);
    m.frame_to_sensor[frame] = name;
  }
  return m;
}

namespace {

Eigen::Vector3d GetVector(CdrReader* r) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = r->Get<double>();
  return v;
}
Eigen::Quaterniond GetQuaternion(CdrReader* r) {
  const double x = r->Get<double>(), y = r->Get<double>(), z = r->Get<double>(), w = r->Get<double>();
  return Eigen::Quaterniond(w, x, y, z);
}
void Skip(CdrReader* r, int doubles) {
  for (int i = 0; i < doubles; ++i) r->Get<double>();
}

// a decoded /tf or /tf_static entry
struct Tf {
  sim::TimeNs t;
  std::string parent, child;
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
};

std::vector<Tf> DecodeTf(CdrReader* r) {
  std::vector<Tf> out(r->GetCount(4 + 4 + 4 + 4 + 56));
  for (auto& t : out) {
    const ros2::Header h = ros2::GetHeader(r);
    t.t = h.stamp_ns;
    t.parent = h.frame_id;
    t.child = r->GetString();
    t.p = GetVector(r);
    t.q = GetQuaternion(r);
  }
  return out;
}

// the PointCloud2 fields by name: (offset, datatype)
struct Cloud {
  sim::TimeNs t;
  std::string frame;
  std::uint32_t width = 0, step = 0;
  std::map<std::string, std::pair<std::uint32_t, std::uint8_t>> fields;
  std::string_view data;
  double Value(const std::string& name, std::size_t i) const {
    const auto& [offset, type] = fields.at(name);
    const char* p = data.data() + i * step + offset;
    if (type == 7) {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    if (type == 6) {
      std::uint32_t u;
      std::memcpy(&u, p, 4);
      return u;
    }
    if (type == 5) {
      std::int32_t i;
      std::memcpy(&i, p, 4);
      return i;
    }
    if (type == 8) {
      double d;
      std::memcpy(&d, p, 8);
      return d;
    }
    throw std::runtime_error("PointCloud2 field '" + name + "' is not float32, float64, int32 or uint32");
  }
};

Cloud DecodeCloud(CdrReader* r) {
  Cloud c;
  const ros2::Header h = ros2::GetHeader(r);
  c.t = h.stamp_ns;
  c.frame = h.frame_id;
  const auto height = r->Get<std::uint32_t>();
  c.width = r->Get<std::uint32_t>() * std::max<std::uint32_t>(height, 1);
  const std::size_t n = r->GetCount(4 + 4 + 1 + 4);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string name = r->GetString();
    const auto offset = r->Get<std::uint32_t>();
    const auto type = r->Get<std::uint8_t>();
    r->Get<std::uint32_t>();
    c.fields[name] = {offset, type};
  }
  if (r->GetBool()) throw std::runtime_error("big-endian PointCloud2 data");
  c.step = r->Get<std::uint32_t>();
  r->Get<std::uint32_t>();
  c.data = r->GetBytes();
  if (static_cast<std::uint64_t>(c.step) * c.width > c.data.size())
    throw std::runtime_error("PointCloud2 data shorter than width × point_step");
  for (const auto& [name, f] : c.fields)
    if (f.first + (f.second == 8 ? 8u : 4u) > c.step) throw std::runtime_error("field '" + name + "' past point_step");
  return c;
}

// sensor_msgs/NavSatFix: a fix (status ≥ STATUS_FIX, finite latitude and longitude) back to x, y of W about
// the geodetic origin (export_topics.h); anything else a dropout (position 0, as gps.csv writes it)
sim::GpsFix DecodeGps(CdrReader* r, const GeodeticOrigin& origin) {
  sim::GpsFix f;
  f.t_ns = ros2::GetHeader(r).stamp_ns;
  const auto status = r->Get<std::int8_t>();
  r->Get<std::uint16_t>();  // service
  const double latitude_deg = r->Get<double>(), longitude_deg = r->Get<double>();
  Skip(r, 1 + 9);  // altitude, position_covariance
  r->Get<std::uint8_t>();
  f.valid = status >= 0 && std::isfinite(latitude_deg) && std::isfinite(longitude_deg);
  if (f.valid) f.p_W_xy = NedFromGeodetic(origin, latitude_deg, longitude_deg);
  return f;
}

// an integer field's value within [lo, hi] (a foreign cloud may hold anything there)
long long Whole(const Cloud& c, const char* name, double lo, double hi) {
  const double v = c.Value(name, 0);
  if (!(v >= lo && v <= hi) || v != std::floor(v))
    throw std::runtime_error(std::string("field '") + name + "' of the first point is not a whole number in range");
  return static_cast<long long>(v);
}

// what the bag holds, keyed by stamp where a side topic completes a main one
struct Decoded {
  std::vector<sim::DvlSample> dvl;
  std::map<sim::TimeNs, std::vector<double>> dvl_beams;
  std::vector<sim::AhrsSample> ahrs;
  std::map<sim::TimeNs, Eigen::Vector3d> rpy, usbl_polar;
  std::vector<sim::DepthSample> depth;
  std::map<sim::TimeNs, double> depth_m;
  std::vector<sim::UsblFix> usbl;
  std::vector<sim::GpsFix> gps;
  std::vector<Cloud> clouds, stripes;
  std::vector<Tf> tf, tf_static;
};

void DecodeMessage(const TopicMap& m, const std::string& topic, CdrReader* r, Decoded* d) {
  if (topic == m.dvl) {
    sim::DvlSample s;
    s.t_ns = ros2::GetHeader(r).stamp_ns;
    s.v_S = GetVector(r);
    Skip(r, 3);
    const double c0 = r->Get<double>();
    s.valid = c0 != -1.0;
    if (!s.valid) s.v_S.setZero();
    d->dvl.push_back(s);
  } else if (topic == m.dvl_beams) {
    const std::size_t dims = r->GetCount(12);
    for (std::size_t i = 0; i < dims; ++i) r->GetString(), r->Get<std::uint32_t>(), r->Get<std::uint32_t>();
    r->Get<std::uint32_t>();
    std::vector<double> v(r->GetCount(8));
    for (double& x : v) x = r->Get<double>();
    d->dvl_beams[static_cast<sim::TimeNs>(d->dvl_beams.size())] = v;  // (by order: no header)
  } else if (topic == m.ahrs) {
    sim::AhrsSample s;
    s.t_ns = ros2::GetHeader(r).stamp_ns;
    const Eigen::Quaterniond q = GetQuaternion(r);
    s.rpy_rad = sim::RpyFromRotation(q.normalized().toRotationMatrix());
    Skip(r, 9);
    s.w_S_radps = GetVector(r);
    d->ahrs.push_back(s);
  } else if (topic == m.ahrs_rpy || topic == m.usbl_polar) {
    const sim::TimeNs t = ros2::GetHeader(r).stamp_ns;
    (topic == m.ahrs_rpy ? d->rpy : d->usbl_polar)[t] = GetVector(r);
  } else if (topic == m.depth) {
    sim::DepthSample s;
    s.t_ns = ros2::GetHeader(r).stamp_ns;
    s.pressure_pa = r->Get<double>();
    s.depth_m = (s.pressure_pa - 101325.0) / (1025.0 * 9.80665);
    d->depth.push_back(s);
  } else if (topic == m.depth_m) {
    const sim::TimeNs t = ros2::GetHeader(r).stamp_ns;
    d->depth_m[t] = GetVector(r).z();
  } else if (topic == m.usbl) {
    sim::UsblFix f;
    f.t_ns = ros2::GetHeader(r).stamp_ns;
    f.valid = true;
    f.p_W = GetVector(r);
    d->usbl.push_back(f);
  } else if (topic == m.mbes) {
    d->clouds.push_back(DecodeCloud(r));
  } else if (topic == m.laser) {
    const Cloud& c = d->stripes.emplace_back(DecodeCloud(r));
    for (const char* f : {"u_px", "v_px"})
      if (!c.fields.count(f)) throw std::runtime_error(std::string("no field '") + f + "'");
    // the counters checked here, where an error names the message (Stripes converts them)
    if (c.width > 0 && c.fields.count("image_index")) Whole(c, "image_index", 0.0, 0x1p53);
    if (c.width > 0 && c.fields.count("scan_index")) Whole(c, "scan_index", 0.0, 4294967295.0);
    if (c.width > 0 && c.fields.count("step")) Whole(c, "step", -2147483648.0, 2147483647.0);
  } else if (topic == m.gps) {
    d->gps.push_back(DecodeGps(r, m.origin));
  } else if (topic == m.tf || topic == m.tf_static) {
    for (auto& t : DecodeTf(r)) (topic == m.tf ? d->tf : d->tf_static).push_back(std::move(t));
  }
}

Decoded DecodeBag(const McapFile& f, const TopicMap& m, const std::string& file) {
  Decoded d;
  const std::vector<std::string> wanted = {m.dvl,        m.dvl_beams, m.ahrs, m.ahrs_rpy, m.depth, m.depth_m,  m.usbl,
                                           m.usbl_polar, m.mbes,      m.gps,  m.laser,    m.tf,    m.tf_static};
  for (const auto& msg : f.messages) {
    const McapChannel& ch = f.channels.at(msg.channel_id);
    if (ch.topic.empty() || std::find(wanted.begin(), wanted.end(), ch.topic) == wanted.end()) continue;
    try {
      if (ch.message_encoding != "cdr") throw std::runtime_error("message encoding '" + ch.message_encoding + "'");
      CdrReader r(msg.data);
      DecodeMessage(m, ch.topic, &r, &d);
    } catch (const std::exception& e) {
      throw sim::InputError(sim::FileLocation{file},
                            "message at " + msg.where + " on topic " + ch.topic + ": " + e.what());
    }
  }
  return d;
}

// the side topics merged into the main records
void CompleteRecords(Decoded* d) {
  for (std::size_t i = 0; i < d->dvl.size(); ++i) {
    const auto it = d->dvl_beams.find(static_cast<sim::TimeNs>(i));
    if (it == d->dvl_beams.end() || it->second.size() != 15) continue;
    const auto& v = it->second;
    auto& s = d->dvl[i];
    s.three_beam = v[1] != 0.0;
    s.altitude_m = v[2];
    for (int k = 0; k < 4; ++k) {
      s.beam_range_m[k] = static_cast<float>(v[3 + k]);
      s.beam_velocity_mps[k] = static_cast<float>(v[7 + k]);
      s.beam_valid[k] = static_cast<std::uint8_t>(v[11 + k]);
    }
  }
  for (auto& s : d->ahrs)
    if (const auto it = d->rpy.find(s.t_ns); it != d->rpy.end()) s.rpy_rad = it->second;
  for (auto& s : d->depth)
    if (const auto it = d->depth_m.find(s.t_ns); it != d->depth_m.end()) s.depth_m = it->second;
  for (auto& f : d->usbl)
    if (const auto it = d->usbl_polar.find(f.t_ns); it != d->usbl_polar.end()) {
      f.slant_range_m = it->second.x();
      f.bearing_rad = it->second.y();
      f.elevation_rad = it->second.z();
    }
}

std::vector<sim::MbesPing> Pings(const Decoded& d, const TopicMap& m) {
  std::map<std::pair<std::string, sim::TimeNs>, const Tf*> mounts;
  for (const auto& t : d.tf)
    if (t.parent == m.base) mounts[{t.child, t.t}] = &t;
  std::map<std::string, const Tf*> statics;
  for (const auto& t : d.tf_static)
    if (t.parent == m.base) statics[t.child] = &t;
  std::vector<sim::MbesPing> pings;
  for (const Cloud& c : d.clouds) {
    sim::MbesPing p;
    p.t_ns = c.t;
    p.ping_index = c.fields.count("ping_index") && c.width ? static_cast<std::uint64_t>(c.Value("ping_index", 0))
                                                           : pings.size();
    p.sweep_index = c.fields.count("sweep_index") && c.width ? static_cast<std::uint32_t>(c.Value("sweep_index", 0))
                                                             : 0u;
    const Tf* mount = mounts.count({c.frame, c.t}) ? mounts.at({c.frame, c.t})
                                                   : (statics.count(c.frame) ? statics.at(c.frame) : nullptr);
    if (mount) p.p_BS_B = mount->p, p.q_BS = mount->q;
    const bool polar = c.fields.count("range_m") && c.fields.count("beam_angle_rad");
    for (std::size_t i = 0; i < c.width; ++i) {
      const Eigen::Vector3d xyz(c.Value("x", i), c.Value("y", i), c.Value("z", i));
      p.range_m.push_back(static_cast<float>(polar ? c.Value("range_m", i) : xyz.norm()));
      p.beam_angle_rad.push_back(
          static_cast<float>(polar ? c.Value("beam_angle_rad", i) : std::atan2(xyz.y(), xyz.z())));
      p.valid.push_back(c.fields.count("valid") ? static_cast<std::uint8_t>(c.Value("valid", i))
                                                : static_cast<std::uint8_t>(xyz.allFinite()));
      p.intensity_db.push_back(c.fields.count("intensity") ? static_cast<float>(c.Value("intensity", i)) : 0.0f);
      p.sigma_range_m.push_back(c.fields.count("sigma_range_m") ? static_cast<float>(c.Value("sigma_range_m", i))
                                                                : 0.02f);
      p.sigma_angle_rad.push_back(c.fields.count("sigma_angle_rad") ? static_cast<float>(c.Value("sigma_angle_rad", i))
                                                                    : 0.002f);
    }
    pings.push_back(std::move(p));
  }
  return pings;
}

// the mirror steps of a scan from the description's scan: {step_begin, step_end, step_stride} (empty when the
// description or a key is missing)
std::vector<int> ScanSteps(const std::optional<std::string>& description) {
  std::vector<int> steps;
  if (!description) return steps;
  try {
    const YAML::Node scan = YAML::Load(*description)["scan"];
    if (!scan || !scan["step_begin"] || !scan["step_end"] || !scan["step_stride"]) return steps;
    const long long begin = scan["step_begin"].as<int>(), end = scan["step_end"].as<int>();
    const long long stride = scan["step_stride"].as<int>();
    if (stride <= 0 || end < begin || (end - begin) / stride >= 1'000'000) return steps;  // (not a scan pattern)
    for (long long k = begin; k <= end; k += stride) steps.push_back(static_cast<int>(k));
  } catch (const YAML::Exception&) {
    steps.clear();  // (seatwin slam refuses a malformed description, naming its key)
  }
  return steps;
}

// /laser/stripes back to the scanner's records (import.h: the counters of an image without detection)
std::vector<sim::LaserStripes> Stripes(const Decoded& d, const std::vector<int>& steps) {
  std::vector<sim::LaserStripes> out;
  for (const Cloud& c : d.stripes) {
    sim::LaserStripes s;
    s.t_ns = c.t;
    const bool counters = c.width > 0 && c.fields.count("image_index");
    s.image_index = counters ? static_cast<std::uint64_t>(Whole(c, "image_index", 0.0, 0x1p53))
                             : (out.empty() ? 0 : out.back().image_index + 1);
    if (counters && c.fields.count("scan_index") && c.fields.count("step")) {
      s.scan_index = static_cast<std::uint32_t>(Whole(c, "scan_index", 0.0, 4294967295.0));
      s.step = static_cast<std::int32_t>(Whole(c, "step", -2147483648.0, 2147483647.0));
    } else if (!steps.empty()) {
      s.scan_index = static_cast<std::uint32_t>(s.image_index / steps.size());
      s.step = steps[s.image_index % steps.size()];
    } else if (!out.empty()) {
      s.scan_index = out.back().scan_index, s.step = out.back().step;
    }
    const bool intensity = c.fields.count("intensity_dn") > 0;
    for (std::size_t i = 0; i < c.width; ++i) {
      s.u_px.push_back(static_cast<float>(c.Value("u_px", i)));
      s.v_px.push_back(static_cast<float>(c.Value("v_px", i)));
      s.intensity_dn.push_back(intensity ? static_cast<float>(c.Value("intensity_dn", i)) : 0.0f);
    }
    out.push_back(std::move(s));
  }
  return out;
}

sim::NominalCalibration Calibration(const McapFile& f, const Decoded& d, const TopicMap& m, const std::string& file) {
  if (const auto it = f.attachments.find(m.calib_attachment); it != f.attachments.end())
    return sim::NominalCalibrationFromJson(it->second, file + ": attachment " + m.calib_attachment);
  sim::NominalCalibration c;
  for (const auto& t : d.tf_static)
    if (t.parent == m.base && m.frame_to_sensor.count(t.child))
      c.X_BS[m.frame_to_sensor.at(t.child)] = sim::FromPositionQuaternion(t.p, t.q.normalized());
  if (!d.usbl.empty()) c.initial_position_W_m = d.usbl.front().p_W;
  return c;
}

template <class T>
void SortByTime(std::vector<T>* v) {
  std::stable_sort(v->begin(), v->end(), [](const T& a, const T& b) { return a.t_ns < b.t_ns; });
}

}  // namespace

ImportedDataset DecodeMcap(std::string bytes, const std::string& topic_map_yaml, const std::string& map_file,
                           const std::string& file, const std::optional<GeodeticOrigin>& origin) {
  TopicMap map = LoadTopicMap(topic_map_yaml, map_file);
  if (origin) map.origin = *origin;
  return DecodeMcap(std::move(bytes), map, file);
}

ImportedDataset DecodeMcap(std::string bytes, const TopicMap& map, const std::string& file) {
  const McapFile mcap = ReadMcap(std::move(bytes), file);
  Decoded d = DecodeBag(mcap, map, file);
  CompleteRecords(&d);
  SortByTime(&d.dvl), SortByTime(&d.ahrs), SortByTime(&d.depth), SortByTime(&d.usbl), SortByTime(&d.gps);
  ImportedDataset out;
  out.pings = Pings(d, map);
  SortByTime(&out.pings);
  out.calib = Calibration(mcap, d, map, file);
  out.dvl = std::move(d.dvl), out.ahrs = std::move(d.ahrs), out.depth = std::move(d.depth);
  out.usbl = std::move(d.usbl), out.gps = std::move(d.gps);
  if (const auto it = mcap.attachments.find("scenario.resolved.yaml"); it != mcap.attachments.end())
    out.scenario_yaml = it->second;
  if (const auto it = mcap.attachments.find(map.laser_description); it != mcap.attachments.end())
    out.laser_description_yaml = it->second;
  out.laser = Stripes(d, ScanSteps(out.laser_description_yaml));
  SortByTime(&out.laser);
  return out;
}

ImportSummary ImportMcap(const fs::path& bag, const fs::path& config, const fs::path& out, bool overwrite,
                         const std::string& seatwin_version, const std::optional<GeodeticOrigin>& origin) {
  sim::OutputPolicy policy;
  policy.overwrite = overwrite;
  policy.inputs = {bag};
  if (!config.empty()) policy.inputs.push_back(config);
  sim::RunDirectory dir(out, policy);  // checked first; removed again on any error below
  const ImportedDataset d =
      config.empty() ? DecodeMcap(sim::ReadFile(bag), TopicsYaml(), "<seatwin topic map>", bag.string(), origin)
                     : DecodeMcap(sim::ReadFile(bag), sim::ReadFile(config), config.string(), bag.string(), origin);
  sim::Manifest manifest;
  manifest.seatwin_version = seatwin_version;
  manifest.scenario_name = "import of " + bag.filename().string();
  auto write = [&](const std::string& rel, const std::string& content) {
    dir.WriteText(rel, content);
    manifest.streams.push_back(rel);
  };
  write("calib/nominal.json", sim::NominalCalibrationToJson(d.calib));
  if (!d.dvl.empty()) write("sensors/dvl/dvl.csv", sim::DvlToCsv(d.dvl));
  if (!d.ahrs.empty()) write("sensors/ahrs/ahrs.csv", sim::AhrsToCsv(d.ahrs));
  if (!d.depth.empty()) write("sensors/depth/depth.csv", sim::DepthToCsv(d.depth));
  if (!d.usbl.empty()) write("sensors/usbl/usbl.csv", sim::UsblToCsv(d.usbl));
  if (!d.pings.empty()) write("sensors/mbes/pings.bin", sim::PingsToBinary(d.pings));
  if (!d.gps.empty()) write("sensors/gps/gps.csv", sim::GpsToCsv(d.gps));
  if (!d.laser.empty()) write("sensors/laser_scanner/stripes.bin", sim::LaserStripesToBinary(d.laser));
  if (d.laser_description_yaml) write("calib/laser_scanner.yaml", *d.laser_description_yaml);
  if (d.scenario_yaml) dir.WriteText("scenario.resolved.yaml", *d.scenario_yaml);
  manifest.complete = true;
  dir.WriteText("manifest.json", sim::ManifestToJson(manifest));
  dir.Commit();
  return {d.dvl.size(), d.ahrs.size(), d.depth.size(), d.usbl.size(), d.pings.size(), d.gps.size(), d.laser.size()};
}

}  // namespace seatwin::mcap
