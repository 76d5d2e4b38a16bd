#include "mcap/export.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <queue>

#include "mcap/export_topics.h"
#include "mcap/laser_images.h"
#include "mcap/laser_scans.h"
#include "mcap/ros2_messages.h"
#include "mcap/run_readers.h"
#include "sim/csv.h"
#include "sim/dataset.h"
#include "sim/error.h"
#include "sim/ply.h"
#include "sim/pose.h"
#include "sim/run_directory.h"
#include "sim/sensor_streams.h"

namespace seatwin::mcap {

namespace {

namespace fs = std::filesystem;

// rosbag2's offered_qos_profiles: reliable, keep-last; transient-local for latched topics (/tf_static)
std::string QosYaml(bool latched) {
  const std::string inf = "\n    sec: 9223372036\n    nsec: 854775807";
  return std::string("- history: 3\n  depth: 0\n  reliability: 1\n  durability: ") + (latched ? "1" : "2") +
         "\n  deadline:" + inf + "\n  lifespan:" + inf + "\n  liveliness: 1\n  liveliness_lease_duration:" + inf +
         "\n  avoid_ros_namespace_conventions: false";
}

ros2::Header H(sim::TimeNs t, const std::string& frame) { return {t, frame}; }

const Eigen::Quaterniond& QEnuToNed() {
  // R_ENU←NED: x_E = y_N, y_E = x_N, z_E = −z_N (a half turn about (1, 1, 0)/√2)
  static const Eigen::Quaterniond q(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0);
  return q;
}

// One topic's messages in time order, made one at a time from the run's files (run_readers.h). A `final`
// stream has one message, stamped with the time of the last message of the others (the maps, the run's
// diagnostics).
class MessageStream {
 public:
  MessageStream(std::string topic, std::string type, bool latched = false, bool final = false)
      : topic(std::move(topic)), type(std::move(type)), latched(latched), final(final) {}
  virtual ~MessageStream() = default;
  virtual bool Next() = 0;  ///< moves to the next message; false after the last
  virtual sim::TimeNs Time() const = 0;
  virtual std::string Message() = 0;  ///< the current message's CDR
  virtual void SetFinalTime(sim::TimeNs) {}
  const std::string topic, type;
  const bool latched, final;
};
using Streams = std::vector<std::unique_ptr<MessageStream>>;

// the records of one reader (TextRecords<R> or PingRecords), optionally only those `keep` accepts
template <class Reader, class Rec>
class RecordStream : public MessageStream {
 public:
  RecordStream(std::string topic, std::string type, std::unique_ptr<Reader> reader,
               std::function<std::string(const Rec&)> make, std::function<bool(const Rec&)> keep = {})
      : MessageStream(std::move(topic), std::move(type)),
        reader_(std::move(reader)),
        make_(std::move(make)),
        keep_(std::move(keep)) {}
  bool Next() override {
    while (reader_->Next())
      if (!keep_ || keep_(reader_->Current())) return true;
    return false;
  }
  sim::TimeNs Time() const override { return reader_->Current().t_ns; }
  std::string Message() override { return make_(reader_->Current()); }

 private:
  std::unique_ptr<Reader> reader_;
  std::function<std::string(const Rec&)> make_;
  std::function<bool(const Rec&)> keep_;
};

template <class Rec>
std::unique_ptr<MessageStream> FromText(const fs::path& file, std::string topic, std::string type,
                                        typename TextRecords<Rec>::Parse parse,
                                        std::function<std::string(const Rec&)> make,
                                        std::function<bool(const Rec&)> keep = {}, bool has_header = true) {
  return std::make_unique<RecordStream<TextRecords<Rec>, Rec>>(
      std::move(topic), std::move(type), std::make_unique<TextRecords<Rec>>(file, std::move(parse), has_header),
      std::move(make), std::move(keep));
}

std::unique_ptr<MessageStream> FromPings(const fs::path& file, std::string topic, std::string type,
                                         std::function<std::string(const sim::MbesPing&)> make) {
  return std::make_unique<RecordStream<PingRecords, sim::MbesPing>>(
      std::move(topic), std::move(type), std::make_unique<PingRecords>(file), std::move(make));
}

// Several streams merged by time (ties: the streams' order), each message kept with its stream: the
// export's message order, and the /tf and /diagnostics topics that several files feed.
class Merge {
 public:
  explicit Merge(Streams streams) : streams_(std::move(streams)) {
    for (std::size_t i = 0; i < streams_.size(); ++i)
      if (!streams_[i]->final && streams_[i]->Next()) heap_.push({streams_[i]->Time(), i});
  }
  /// Moves to the next message; false after the last (the final streams last, at the latest time).
  bool Next() {
    if (current_ != kNone && !streams_[current_]->final && streams_[current_]->Next())
      heap_.push({streams_[current_]->Time(), current_});
    if (!heap_.empty()) {
      current_ = heap_.top().second;
      last_ns_ = heap_.top().first;
      heap_.pop();
      return true;
    }
    for (; next_final_ < streams_.size(); ++next_final_)
      if (streams_[next_final_]->final) {
        streams_[next_final_]->SetFinalTime(last_ns_);
        if (streams_[next_final_]->Next()) {
          current_ = next_final_++;
          return true;
        }
      }
    return false;
  }
  std::size_t current() const { return current_; }
  MessageStream& stream() { return *streams_[current_]; }
  const Streams& streams() const { return streams_; }

 private:
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  using Item = std::pair<sim::TimeNs, std::size_t>;
  Streams streams_;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap_;
  std::size_t current_ = kNone, next_final_ = 0;
  sim::TimeNs last_ns_ = 0;
};

// one message: /tf_static at t = 0, or a final one (its time set by the merge)
class OneMessage : public MessageStream {
 public:
  OneMessage(std::string topic, std::string type, bool latched, bool final,
             std::function<std::string(sim::TimeNs)> make)
      : MessageStream(std::move(topic), std::move(type), latched, final), make_(std::move(make)) {}
  bool Next() override { return !done_ && (done_ = true); }
  sim::TimeNs Time() const override { return t_; }
  std::string Message() override { return make_(t_); }
  void SetFinalTime(sim::TimeNs t) override { t_ = t; }

 private:
  std::function<std::string(sim::TimeNs)> make_;
  sim::TimeNs t_ = 0;
  bool done_ = false;
};

// truth/trajectory.tum with the body velocities of truth/velocity.csv at the same time stamps
class TruthRecords {
 public:
  explicit TruthRecords(const fs::path& dir) : tum_(dir / "truth/trajectory.tum", sim::TrajectoryFromTum, false) {
    if (fs::exists(dir / "truth/velocity.csv"))
      velocity_ = std::make_unique<TextRecords<sim::TrajectorySample>>(dir / "truth/velocity.csv", VelocityCsv, true);
  }
  bool Next() {
    if (!tum_.Next()) return false;
    current_ = tum_.Current();
    while (velocity_ && !velocity_done_ && (!velocity_started_ || velocity_->Current().t_ns < current_.t_ns)) {
      velocity_started_ = true;
      velocity_done_ = !velocity_->Next();
    }
    if (velocity_ && !velocity_done_ && velocity_->Current().t_ns == current_.t_ns)
      current_.nu_B = velocity_->Current().nu_B;
    return true;
  }
  const sim::TrajectorySample& Current() const { return current_; }

 private:
  static std::vector<sim::TrajectorySample> VelocityCsv(const std::string& text, const std::string& file) {
    sim::CsvReader csv(text, "t_s,u_mps,v_mps,w_mps,p_radps,q_radps,r_radps", file);
    std::vector<sim::TrajectorySample> out;
    while (csv.NextRow()) {
      sim::TrajectorySample s;
      s.t_ns = csv.Time();
      for (int k = 0; k < 6; ++k) s.nu_B[k] = csv.Num();
      out.push_back(s);
    }
    return out;
  }
  TextRecords<sim::TrajectorySample> tum_;
  std::unique_ptr<TextRecords<sim::TrajectorySample>> velocity_;
  bool velocity_started_ = false, velocity_done_ = false;
  sim::TrajectorySample current_;
};

// the pose covariance of an estimate at time t: that of the submap whose pings span t (est/submaps.csv,
// on [x y z φ θ ψ] of X_WI in world_ned, which is ROS's (x, y, z, rotation about X, Y, Z) of the fixed-axis
// roll-pitch-yaw, REP 103); 0 outside every submap. Times must not decrease from call to call.
class CovarianceAt {
 public:
  CovarianceAt(std::shared_ptr<const std::vector<SubmapCovariance>> submaps, bool dr)
      : submaps_(std::move(submaps)), dr_(dr) {}
  std::array<double, 36> operator()(sim::TimeNs t) {
    std::array<double, 36> out{};
    while (k_ < submaps_->size() && (*submaps_)[k_].last_ns < t) ++k_;
    if (k_ == submaps_->size() || (*submaps_)[k_].first_ns > t) return out;
    const sim::Matrix6d& P = dr_ ? (*submaps_)[k_].P_dr : (*submaps_)[k_].P_slam;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) out[6 * r + c] = P(r, c);
    return out;
  }

 private:
  std::shared_ptr<const std::vector<SubmapCovariance>> submaps_;
  bool dr_;
  std::size_t k_ = 0;
};

std::string OdometryOf(const sim::TrajectorySample& s, const std::string& child, const std::array<double, 36>& cov) {
  ros2::Odometry o;
  o.header = H(s.t_ns, "world_ned");
  o.child_frame_id = child;
  o.position = s.X_WB.head<3>();
  o.orientation = sim::ToQuaternion(s.X_WB);
  o.pose_covariance = cov;
  o.linear = s.nu_B.head<3>();
  o.angular = s.nu_B.tail<3>();
  return ros2::OdometryMessage(o);
}

std::string TfOf(const sim::TrajectorySample& x, const std::string& child) {
  return ros2::TfMessage({{H(x.t_ns, "world_ned"), child, x.X_WB.head<3>(), sim::ToQuaternion(x.X_WB)}});
}

template <class Reader>
std::unique_ptr<MessageStream> Of(std::string topic, std::string type, std::unique_ptr<Reader> reader,
                                  std::function<std::string(const sim::TrajectorySample&)> make) {
  return std::make_unique<RecordStream<Reader, sim::TrajectorySample>>(std::move(topic), std::move(type),
                                                                       std::move(reader), std::move(make));
}

// /tf_static; /tf (truth, DR, SLAM poses and the multibeam's per-ping mount: four streams, in that order)
void AddTransforms(const fs::path& dir, const std::optional<sim::NominalCalibration>& calib, Streams* out) {
  std::vector<ros2::Transform> statics = {{H(0, "map"), "world_ned", Eigen::Vector3d::Zero(), QEnuToNed()}};
  if (calib)
    for (const auto& [sensor, X_BS] : calib->X_BS)
      statics.push_back({H(0, "base_link_frd"), sensor, X_BS.head<3>(), sim::ToQuaternion(X_BS)});
  out->push_back(std::make_unique<OneMessage>("/tf_static", "tf2_msgs/TFMessage", true, false,
                                              [statics](sim::TimeNs) { return ros2::TfMessage(statics); }));
  if (fs::exists(dir / "truth/trajectory.tum"))
    out->push_back(Of("/tf", "tf2_msgs/TFMessage",
                      std::make_unique<TextRecords<sim::TrajectorySample>>(dir / "truth/trajectory.tum",
                                                                           sim::TrajectoryFromTum, false),
                      [](const sim::TrajectorySample& x) { return TfOf(x, "base_link_frd"); }));
  for (const char* est : {"dr", "slam"}) {
    const fs::path file = dir / "est" / (std::string(est) + ".tum");
    if (!fs::exists(file)) continue;
    const std::string child = std::string(est) + "/base_link_frd";
    out->push_back(Of("/tf", "tf2_msgs/TFMessage",
                      std::make_unique<TextRecords<sim::TrajectorySample>>(file, sim::TrajectoryFromTum, false),
                      [child](const sim::TrajectorySample& x) { return TfOf(x, child); }));
  }
  if (fs::exists(dir / "sensors/mbes/pings.bin"))
    out->push_back(FromPings(dir / "sensors/mbes/pings.bin", "/tf", "tf2_msgs/TFMessage", [](const sim::MbesPing& p) {
      return ros2::TfMessage({{H(p.t_ns, "base_link_frd"), "mbes", p.p_BS_B, p.q_BS}});
    }));
}

void AddOdometry(const fs::path& dir, Streams* out) {
  if (fs::exists(dir / "truth/trajectory.tum"))
    out->push_back(Of("/truth/odometry", "nav_msgs/Odometry", std::make_unique<TruthRecords>(dir),
                      [](const sim::TrajectorySample& s) { return OdometryOf(s, "base_link_frd", {}); }));
  const auto submaps = std::make_shared<const std::vector<SubmapCovariance>>(ReadSubmapCovariances(dir));
  for (const std::string est : {"dr", "slam"}) {
    const fs::path file = dir / "est" / (est + ".tum");
    if (!fs::exists(file)) continue;
    const std::string child = est + "/base_link_frd", topic = std::string("/").append(est).append("/odometry");
    auto cov = std::make_shared<CovarianceAt>(submaps, est == "dr");
    out->push_back(Of(topic, "nav_msgs/Odometry",
                      std::make_unique<TextRecords<sim::TrajectorySample>>(file, sim::TrajectoryFromTum, false),
                      [child, cov](const sim::TrajectorySample& s) { return OdometryOf(s, child, (*cov)(s.t_ns)); }));
  }
}

void AddDvlAndAhrs(const fs::path& dir, Streams* out) {
  const fs::path dvl = dir / "sensors/dvl/dvl.csv", ahrs = dir / "sensors/ahrs/ahrs.csv";
  if (fs::exists(dvl)) {
    out->push_back(FromText<sim::DvlSample>(
        dvl, "/dvl", "geometry_msgs/TwistWithCovarianceStamped", sim::DvlFromCsv, [](const sim::DvlSample& s) {
          std::array<double, 36> cov{};
          if (!s.valid) cov[0] = -1.0;  // no bottom lock: the ROS "ignore this measurement"
          return ros2::TwistWithCovarianceStamped(H(s.t_ns, "dvl"), s.valid ? s.v_S : Eigen::Vector3d::Zero(),
                                                  Eigen::Vector3d::Zero(), cov);
        }));
    out->push_back(FromText<sim::DvlSample>(
        dvl, "/dvl/beams", "std_msgs/Float64MultiArray", sim::DvlFromCsv, [](const sim::DvlSample& s) {
          std::vector<double> v = {s.valid ? 1.0 : 0.0, s.three_beam ? 1.0 : 0.0, s.altitude_m};
          for (float r : s.beam_range_m) v.push_back(r);
          for (float r : s.beam_velocity_mps) v.push_back(r);
          for (auto ok : s.beam_valid) v.push_back(ok);
          return ros2::Float64MultiArray(
              "valid,three_beam,altitude_m,beam_range_m[4],beam_velocity_mps[4],beam_valid[4]", v);
        }));
  }
  if (fs::exists(ahrs)) {
    out->push_back(
        FromText<sim::AhrsSample>(ahrs, "/imu", "sensor_msgs/Imu", sim::AhrsFromCsv, [](const sim::AhrsSample& s) {
          const Eigen::Quaterniond q(sim::RotationFromRpy(s.rpy_rad[0], s.rpy_rad[1], s.rpy_rad[2]));
          return ros2::ImuMessage(H(s.t_ns, "ahrs"), q, {}, s.w_S_radps, {});
        }));
    out->push_back(FromText<sim::AhrsSample>(
        ahrs, "/ahrs/rpy", "geometry_msgs/Vector3Stamped", sim::AhrsFromCsv,
        [](const sim::AhrsSample& s) { return ros2::Vector3Stamped(H(s.t_ns, "ahrs"), s.rpy_rad); }));
  }
}

void AddDepthAndUsbl(const fs::path& dir, Streams* out) {
  const fs::path depth = dir / "sensors/depth/depth.csv", usbl = dir / "sensors/usbl/usbl.csv";
  if (fs::exists(depth)) {
    out->push_back(FromText<sim::DepthSample>(
        depth, "/depth", "sensor_msgs/FluidPressure", sim::DepthFromCsv,
        [](const sim::DepthSample& s) { return ros2::FluidPressureMessage(H(s.t_ns, "depth"), s.pressure_pa, 0.0); }));
    out->push_back(FromText<sim::DepthSample>(depth, "/depth/depth_m", "geometry_msgs/PointStamped", sim::DepthFromCsv,
                                              [](const sim::DepthSample& s) {
                                                return ros2::PointStamped(H(s.t_ns, "depth"), {0.0, 0.0, s.depth_m});
                                              }));
  }
  if (!fs::exists(usbl)) return;
  const auto valid = [](const sim::UsblFix& f) { return f.valid; };
  out->push_back(FromText<sim::UsblFix>(
      usbl, "/usbl", "geometry_msgs/PointStamped", sim::UsblFromCsv,
      [](const sim::UsblFix& f) { return ros2::PointStamped(H(f.t_ns, "world_ned"), f.p_W); }, valid));
  out->push_back(FromText<sim::UsblFix>(
      usbl, "/usbl/polar", "geometry_msgs/Vector3Stamped", sim::UsblFromCsv,
      [](const sim::UsblFix& f) {
        return ros2::Vector3Stamped(H(f.t_ns, "usbl_transceiver"), {f.slant_range_m, f.bearing_rad, f.elevation_rad});
      },
      valid));
}

// the maps: one latched message each, at the end of the run (the PLY is read when the message is made)
void AddMaps(const fs::path& dir, Streams* out) {
  for (const char* est : {"dr", "slam"}) {
    const fs::path file = dir / "est" / (std::string(est) + "_map.ply");
    if (!fs::exists(file)) continue;
    out->push_back(std::make_unique<OneMessage>(
        "/map/" + std::string(est), "sensor_msgs/PointCloud2", true, true,
        [file](sim::TimeNs t) { return MapCloud(sim::PlyFromBinary(sim::ReadFile(file), file.string()), t); }));
  }
}

// a sensor's validity as /diagnostics: one status at its first record and at every change
template <class Reader, class Rec>
class TransitionStream : public MessageStream {
 public:
  TransitionStream(std::string sensor, std::unique_ptr<Reader> reader, std::function<bool(const Rec&)> ok,
                   std::string ok_message, std::string dropout_message)
      : MessageStream("/diagnostics", "diagnostic_msgs/DiagnosticArray"),
        sensor_(std::move(sensor)),
        reader_(std::move(reader)),
        ok_(std::move(ok)),
        messages_{std::move(dropout_message), std::move(ok_message)} {}
  bool Next() override {
    while (reader_->Next()) {
      const bool ok = ok_(reader_->Current());
      if (started_ && ok == ok_now_) continue;
      dropouts_ += !ok;
      started_ = true;
      ok_now_ = ok;
      return true;
    }
    return false;
  }
  sim::TimeNs Time() const override { return reader_->Current().t_ns; }
  std::string Message() override {
    return ros2::DiagnosticArray(H(Time(), ""), {SensorStatus(sensor_, ok_now_, messages_[ok_now_], dropouts_)});
  }

 private:
  std::string sensor_;
  std::unique_ptr<Reader> reader_;
  std::function<bool(const Rec&)> ok_;
  std::string messages_[2];
  bool started_ = false, ok_now_ = false;
  std::int64_t dropouts_ = 0;
};

template <class Rec>
std::unique_ptr<MessageStream> Transitions(const fs::path& file, std::string sensor,
                                           typename TextRecords<Rec>::Parse parse, std::string ok, std::string lost) {
  return std::make_unique<TransitionStream<TextRecords<Rec>, Rec>>(
      std::move(sensor), std::make_unique<TextRecords<Rec>>(file, std::move(parse), true),
      [](const Rec& r) { return r.valid; }, std::move(ok), std::move(lost));
}

// /mbes/detections, /gps, /diagnostics (docs/mcap.md)
void AddDetectionsGpsDiagnostics(const fs::path& dir, const std::optional<sim::NominalCalibration>& calib,
                                 const GeodeticOrigin& origin, Streams* out) {
  const fs::path pings = dir / "sensors/mbes/pings.bin", gps = dir / "sensors/gps/gps.csv";
  if (fs::exists(pings))
    out->push_back(FromPings(pings, "/mbes/detections", "sensor_msgs/PointCloud2", PingDetections));
  if (fs::exists(gps)) {
    double sigma_m = 0.0;  // (unknown: covariance type UNKNOWN)
    if (calib && calib->noise.count("gps") && calib->noise.at("gps").count("horizontal_sigma_m"))
      sigma_m = calib->noise.at("gps").at("horizontal_sigma_m");
    out->push_back(
        FromText<sim::GpsFix>(gps, "/gps", "sensor_msgs/NavSatFix", sim::GpsFromCsv,
                              [origin, sigma_m](const sim::GpsFix& f) { return GpsMessage(f, origin, sigma_m); }));
  }
  const fs::path dvl = dir / "sensors/dvl/dvl.csv", usbl = dir / "sensors/usbl/usbl.csv";
  if (fs::exists(dvl))
    out->push_back(Transitions<sim::DvlSample>(dvl, "dvl", sim::DvlFromCsv, "bottom lock", "no bottom lock"));
  if (fs::exists(usbl))
    out->push_back(Transitions<sim::UsblFix>(usbl, "usbl", sim::UsblFromCsv, "fix", "no fix (dropout)"));
  if (fs::exists(gps))
    out->push_back(
        Transitions<sim::GpsFix>(gps, "gps", sim::GpsFromCsv, "fix", "no fix (antenna under water, or a dropout)"));
  if (fs::exists(pings))
    out->push_back(std::make_unique<TransitionStream<PingRecords, sim::MbesPing>>(
        "mbes", std::make_unique<PingRecords>(pings),
        [](const sim::MbesPing& p) { return std::find(p.valid.begin(), p.valid.end(), 1) != p.valid.end(); },
        "detections", "no detection in the ping"));
  if (fs::exists(dir / "manifest.json")) {
    const auto warnings =
        sim::ManifestFromJson(sim::ReadFile(dir / "manifest.json"), (dir / "manifest.json").string()).warnings;
    out->push_back(std::make_unique<OneMessage>(
        "/diagnostics", "diagnostic_msgs/DiagnosticArray", false, true,
        [warnings](sim::TimeNs t) { return ros2::DiagnosticArray(H(t, ""), {RunStatus(warnings)}); }));
  }
}

// the per-scan clouds (laser_scans.h), one message per scan at its first image's time
class ScanStream : public MessageStream {
 public:
  ScanStream(const fs::path& scans, const fs::path& stripes)
      : MessageStream("/laser/points", "sensor_msgs/PointCloud2"), scans_(scans, stripes) {}
  bool Next() override { return scans_.Next(); }
  sim::TimeNs Time() const override { return scans_.Time(); }
  std::string Message() override { return scans_.Message(); }

 private:
  LaserScanStream scans_;
};

// the laser camera's images (laser_images.h), one message per image file of the index, read one at a time
class ImageStream : public MessageStream {
 public:
  explicit ImageStream(const fs::path& index)
      : MessageStream("/laser/image", "sensor_msgs/Image"),
        dir_(index.parent_path()),
        rows_(ReadLaserImageIndex(index)) {}
  bool Next() override { return ++next_ <= rows_.size(); }
  sim::TimeNs Time() const override { return rows_[next_ - 1].t_ns; }
  std::string Message() override {
    return ImageMessage(ReadMono16Png(dir_ / rows_[next_ - 1].file), Time(), "laser_scanner");
  }

 private:
  fs::path dir_;
  std::vector<LaserImageEntry> rows_;
  std::size_t next_ = 0;
};

// the laser scanner: its stripe pixels per mirror step, its images when written, its clouds per scan
// (docs/mcap.md)
void AddLaser(const fs::path& dir, Streams* out) {
  const fs::path stripes = dir / "sensors/laser_scanner/stripes.bin", scans = dir / "sensors/laser_scanner/scans";
  if (!fs::exists(stripes)) {
    if (!LaserScanFiles(scans).empty())
      throw sim::InputError(sim::FileLocation{scans.string()},
                            "scan clouds without sensors/laser_scanner/stripes.bin (the times of their images)");
    return;
  }
  out->push_back(std::make_unique<RecordStream<StripeRecords, sim::LaserStripes>>(
      "/laser/stripes", "sensor_msgs/PointCloud2", std::make_unique<StripeRecords>(stripes), StripesCloud));
  if (const fs::path index = dir / "sensors/laser_scanner/images/index.csv"; fs::exists(index))
    out->push_back(std::make_unique<ImageStream>(index));
  if (!LaserScanFiles(scans).empty()) out->push_back(std::make_unique<ScanStream>(scans, stripes));
}

std::optional<sim::NominalCalibration> Calibration(const fs::path& dir, std::string* json) {
  if (!fs::exists(dir / "calib/nominal.json")) return std::nullopt;
  *json = sim::ReadFile(dir / "calib/nominal.json");
  return sim::NominalCalibrationFromJson(*json, (dir / "calib/nominal.json").string());
}

// every stream of the run, in the order that breaks ties between equal times
Streams RunStreams(const fs::path& dir, const std::optional<sim::NominalCalibration>& calib,
                   const GeodeticOrigin& origin) {
  Streams s;
  AddTransforms(dir, calib, &s);
  AddOdometry(dir, &s);
  AddDvlAndAhrs(dir, &s);
  AddDepthAndUsbl(dir, &s);
  if (fs::exists(dir / "sensors/mbes/pings.bin"))
    s.push_back(FromPings(dir / "sensors/mbes/pings.bin", "/mbes/points", "sensor_msgs/PointCloud2", PingCloud));
  AddLaser(dir, &s);
  AddMaps(dir, &s);
  AddDetectionsGpsDiagnostics(dir, calib, origin, &s);
  return s;
}
}  // namespace

ExportSummary ExportRun(const fs::path& run_dir, sim::ByteSink* sink, const WriterOptions& options,
                        const GeodeticOrigin& origin) {
  if (!fs::is_directory(run_dir)) throw sim::InputError(sim::FileLocation{run_dir.string()}, "not a run directory");
  std::string calib_json;
  const std::optional<sim::NominalCalibration> calib = Calibration(run_dir, &calib_json);
  Merge merge(RunStreams(run_dir, calib, origin));
  Writer w(sink, options);
  std::map<std::string, std::uint16_t> schemas, channel_of_topic;
  std::vector<std::uint16_t> channels;  // per stream
  for (const auto& s : merge.streams()) {
    if (!schemas.count(s->type))
      schemas[s->type] = w.AddSchema(ros2::SchemaName(s->type), "ros2msg", ros2::SchemaText(s->type));
    if (!channel_of_topic.count(s->topic))
      channel_of_topic[s->topic] = w.AddChannel(schemas[s->type], s->topic, "cdr",
                                                {{"offered_qos_profiles", QosYaml(s->latched)}});
    channels.push_back(channel_of_topic[s->topic]);
  }
  if (calib) w.AddAttachment("calib/nominal.json", "application/json", 0, calib_json);
  // the estimator settings and the laser scanner's description travel with the data (seatwin slam reads them)
  for (const char* yaml : {"scenario.resolved.yaml", "calib/laser_scanner.yaml"})
    if (fs::exists(run_dir / yaml)) w.AddAttachment(yaml, "application/yaml", 0, sim::ReadFile(run_dir / yaml));
  // every message in time order (ties: the streams' order, then the stream's own)
  while (merge.Next()) {
    const auto t = static_cast<std::uint64_t>(std::max<sim::TimeNs>(merge.stream().Time(), 0));
    w.WriteMessage(channels[merge.current()], t, t, merge.stream().Message());
  }
  w.Finish();
  return {w.message_count(), channel_of_topic.size()};
}
std::string TopicsYaml(const GeodeticOrigin& origin) {
  return "# seatwin's topic map (docs/mcap.md): what `seatwin import mcap` reads without --config\n"
         "dvl: {topic: /dvl, beams: /dvl/beams, frame: dvl}\n"
         "ahrs: {topic: /imu, rpy: /ahrs/rpy, frame: ahrs}\n"
         "depth: {topic: /depth, depth_m: /depth/depth_m, frame: depth}\n"
         "usbl: {topic: /usbl, polar: /usbl/polar, frame: usbl_transceiver}\n"
         "mbes: {topic: /mbes/points, frame: mbes}\n"
         "gps: {topic: /gps, frame: gps, geodetic_origin: [" +
         sim::FormatDouble(origin.latitude_deg) + ", " + sim::FormatDouble(origin.longitude_deg) + ", " +
         sim::FormatDouble(origin.altitude_m) +
         "]}\n"
         "laser: {topic: /laser/stripes, frame: laser_scanner, description: calib/laser_scanner.yaml}\n"
         "tf: {dynamic: /tf, static: /tf_static, world: world_ned, base: base_link_frd}\n"
         "calib: {attachment: calib/nominal.json}\n";
}

fs::path TopicsPathFor(const fs::path& mcap_path) {
  fs::path p = mcap_path;
  p.replace_extension(".topics.yaml");
  return p;
}

ExportSummary ExportRunToFile(const fs::path& run_dir, const fs::path& out, const WriterOptions& options,
                              bool overwrite, const GeodeticOrigin& origin) {
  const fs::path target = sim::NormalisedPath(out), run = sim::NormalisedPath(run_dir);
  const fs::path topics = TopicsPathFor(target);
  for (const fs::path& p : {target, topics}) {
    const auto rel = p.lexically_relative(run);
    if (p == run || (!rel.empty() && *rel.begin() != ".."))
      throw sim::InputError(sim::FileLocation{p.string()},
                            "--out: inside the run directory " + run.string() + " (an input)");
    if (fs::is_directory(p)) throw sim::InputError(sim::FileLocation{p.string()}, "--out: is a folder");
    if (fs::exists(fs::symlink_status(p)) && !overwrite)
      throw sim::InputError(sim::FileLocation{p.string()}, "--out: exists (give --overwrite to replace it)");
  }
  sim::FileSink sink(target);
  const ExportSummary summary = ExportRun(run, &sink, options, origin);
  sink.Close();
  sim::WriteFileAtomically(topics, TopicsYaml(origin));
  return summary;
}

}  // namespace seatwin::mcap
