#include "mcap/export_topics.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "sim/error.h"

namespace seatwin::mcap {

namespace {

constexpr double kWgs84A = 6378137.0, kWgs84F = 1.0 / 298.257223563;
constexpr double kWgs84E2 = kWgs84F * (2.0 - kWgs84F);

ros2::Header H(sim::TimeNs t, const std::string& frame) { return {t, frame}; }

}  // namespace

double MeridianRadiusM(double latitude_rad) {
  const double s = std::sin(latitude_rad);
  return kWgs84A * (1.0 - kWgs84E2) / std::pow(1.0 - kWgs84E2 * s * s, 1.5);
}

double PrimeVerticalRadiusM(double latitude_rad) {
  const double s = std::sin(latitude_rad);
  return kWgs84A / std::sqrt(1.0 - kWgs84E2 * s * s);
}

Eigen::Vector2d GeodeticFromNed(const GeodeticOrigin& origin, double x_north_m, double y_east_m) {
  const double deg = 180.0 / std::numbers::pi, phi0 = origin.latitude_deg / deg;
  return {origin.latitude_deg + deg * x_north_m / MeridianRadiusM(phi0),
          origin.longitude_deg + deg * y_east_m / (PrimeVerticalRadiusM(phi0) * std::cos(phi0))};
}

Eigen::Vector2d NedFromGeodetic(const GeodeticOrigin& origin, double latitude_deg, double longitude_deg) {
  const double deg = 180.0 / std::numbers::pi, phi0 = origin.latitude_deg / deg;
  return {(latitude_deg - origin.latitude_deg) / deg * MeridianRadiusM(phi0),
          (longitude_deg - origin.longitude_deg) / deg * PrimeVerticalRadiusM(phi0) * std::cos(phi0)};
}

// the ping in S: beam i at g(δ_i) = r_i·[0, sin β_i, cos β_i] with its polar measurement and 1σ's
std::string PingCloud(const sim::MbesPing& p) {
  using enum ros2::FieldType;
  ros2::CloudPoints cloud({{"x"},
                           {"y"},
                           {"z"},
                           {"intensity"},
                           {"range_m"},
                           {"beam_angle_rad"},
                           {"sigma_range_m"},
                           {"sigma_angle_rad"},
                           {"valid", kUint32},
                           {"ping_index", kUint32},
                           {"sweep_index", kUint32}});
  cloud.Reserve(p.beam_count());
  const auto ping_index = static_cast<double>(static_cast<std::uint32_t>(p.ping_index));
  for (std::size_t i = 0; i < p.beam_count(); ++i) {
    const float r = p.range_m[i], b = p.beam_angle_rad[i];
    cloud.Add({0.0f, r * std::sin(b), r * std::cos(b), p.intensity_db[i], r, b, p.sigma_range_m[i],
               p.sigma_angle_rad[i], double(p.valid[i]), ping_index, double(p.sweep_index)});
  }
  return cloud.Message(H(p.t_ns, "mbes"));
}

Eigen::Matrix2d DetectionCovarianceYz(double r, double b, double sigma_r, double sigma_b) {
  const double s = std::sin(b), c = std::cos(b), vr = sigma_r * sigma_r, vb = r * r * sigma_b * sigma_b;  // Eq (16)
  Eigen::Matrix2d P;
  P << s * s * vr + c * c * vb, s * c * (vr - vb), s * c * (vr - vb), c * c * vr + s * s * vb;
  return P;
}

std::string PingDetections(const sim::MbesPing& p) {
  using enum ros2::FieldType;
  ros2::CloudPoints cloud({{"x"},
                           {"y"},
                           {"z"},
                           {"intensity"},
                           {"range_m"},
                           {"beam_angle_rad"},
                           {"sigma_range_m"},
                           {"sigma_angle_rad"},
                           {"var_y_m2"},
                           {"var_z_m2"},
                           {"cov_yz_m2"},
                           {"beam", kUint32},
                           {"ping_index", kUint32}});
  const auto ping_index = static_cast<double>(static_cast<std::uint32_t>(p.ping_index));
  for (std::size_t i = 0; i < p.beam_count(); ++i) {
    if (!p.valid[i]) continue;
    const double r = p.range_m[i], b = p.beam_angle_rad[i], sr = p.sigma_range_m[i], sb = p.sigma_angle_rad[i];
    const Eigen::Matrix2d P = DetectionCovarianceYz(r, b, sr, sb);
    cloud.Add({0.0, r * std::sin(b), r * std::cos(b), double(p.intensity_db[i]), r, b, sr, sb, P(0, 0), P(1, 1),
               P(0, 1), double(i), ping_index});
  }
  return cloud.Message(H(p.t_ns, "mbes"));
}

std::string StripesCloud(const sim::LaserStripes& s) {
  using enum ros2::FieldType;
  ros2::CloudPoints cloud(
      {{"u_px"}, {"v_px"}, {"intensity_dn"}, {"image_index", kUint32}, {"scan_index", kUint32}, {"step", kInt32}});
  cloud.Reserve(s.pixel_count());
  const auto image = static_cast<double>(static_cast<std::uint32_t>(s.image_index));
  for (std::size_t i = 0; i < s.pixel_count(); ++i)
    cloud.Add({s.u_px[i], s.v_px[i], s.intensity_dn[i], image, double(s.scan_index), double(s.step)});
  return cloud.Message(H(s.t_ns, "laser_scanner"));
}

std::string MapCloud(const sim::PlyTable& t, sim::TimeNs stamp) {
  const auto* x = t.Float("x");
  const auto* y = t.Float("y");
  const auto* z = t.Float("z");
  const auto* submap = t.Int("submap");
  if (!x || !y || !z)
    throw sim::InputError(sim::FileLocation{"est/*_map.ply"}, "map PLY without float x, y, z columns");
  ros2::CloudPoints cloud({{"x"}, {"y"}, {"z"}, {"submap", ros2::FieldType::kUint32}});
  cloud.Reserve(x->size());
  for (std::size_t i = 0; i < x->size(); ++i)
    cloud.Add({(*x)[i], (*y)[i], (*z)[i], submap ? double(static_cast<std::uint32_t>((*submap)[i])) : 0.0});
  return cloud.Message(H(stamp, "world_ned"));
}

std::string GpsMessage(const sim::GpsFix& f, const GeodeticOrigin& origin, double sigma_horizontal_m) {
  ros2::NavSatFix m;
  m.header = H(f.t_ns, "gps");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!f.valid) {
    m.status = -1;
    m.latitude_deg = m.longitude_deg = m.altitude_m = nan;
    return ros2::NavSatFixMessage(m);
  }
  const Eigen::Vector2d ll = GeodeticFromNed(origin, f.p_W_xy.x(), f.p_W_xy.y());
  m.status = 0;
  m.latitude_deg = ll.x();
  m.longitude_deg = ll.y();
  m.altitude_m = nan;
  m.position_covariance[0] = m.position_covariance[4] = sigma_horizontal_m * sigma_horizontal_m;
  m.covariance_type = 2;
  return ros2::NavSatFixMessage(m);
}

ros2::DiagnosticStatus SensorStatus(const std::string& sensor, bool ok, const std::string& message,
                                    std::int64_t dropouts) {
  return {static_cast<std::uint8_t>(ok ? 0 : 1),
          "seatwin/" + sensor,
          message,
          sensor,
          {{"dropouts", std::to_string(dropouts)}}};
}

ros2::DiagnosticStatus RunStatus(const std::map<std::string, std::int64_t>& warnings) {
  ros2::DiagnosticStatus s;
  std::int64_t total = 0;
  for (const auto& [kind, count] : warnings) {
    s.values.emplace_back(kind, std::to_string(count));
    total += count;
  }
  s.level = total == 0 ? 0 : 1;
  s.name = "seatwin/run";
  s.message = total == 0 ? "no warnings" : std::to_string(total) + " warnings (manifest.json)";
  s.hardware_id = "seatwin";
  return s;
}

}  // namespace seatwin::mcap
