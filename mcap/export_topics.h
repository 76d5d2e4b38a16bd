#pragma once
/// @file
/// The messages of the export's sensor topics built from one record each (export.h; topics, frames and units:
/// docs/mcap.md): the multibeam ping as a cloud and as its detections, the maps, the GPS fix as a
/// NavSatFix, and the diagnostics of the sensors' dropouts.

#include <Eigen/Core>
#include <map>
#include <string>

#include "mcap/ros2_messages.h"
#include "sim/ply.h"
#include "sim/records.h"

namespace seatwin::mcap {

/// Where W's origin is on the WGS-84 ellipsoid (a seatwin world has no datum: `export --geodetic-origin`).
struct GeodeticOrigin {
  double latitude_deg = 0.0, longitude_deg = 0.0, altitude_m = 0.0;
};

/// WGS-84 (a = 6378137 m, f = 1/298.257223563) meridian and prime-vertical radii of curvature at φ:
///   M(φ) = a (1 − e²) / (1 − e² sin²φ)^{3/2},   N(φ) = a / (1 − e² sin²φ)^{1/2}.
double MeridianRadiusM(double latitude_rad);
double PrimeVerticalRadiusM(double latitude_rad);

/// A point of W (NED, m) as latitude, longitude (deg) in the local-tangent-plane approximation at the origin:
///   φ = φ0 + x_N / M(φ0),   λ = λ0 + y_E / (N(φ0) cos φ0)
/// (the error grows as (d/R)²: below 1 cm within 1 km of the origin at mid latitudes).
Eigen::Vector2d GeodeticFromNed(const GeodeticOrigin& origin, double x_north_m, double y_east_m);

/// The inverse of GeodeticFromNed (`seatwin import mcap`): x_N = (φ − φ0) M(φ0), y_E = (λ − λ0) N(φ0) cos φ0,
/// angles in rad; returns (x_N, y_E) in m.
Eigen::Vector2d NedFromGeodetic(const GeodeticOrigin& origin, double latitude_deg, double longitude_deg);

/// /mbes/points: the whole ping in S, one point per beam (docs/mcap.md).
std::string PingCloud(const sim::MbesPing& p);

/// The covariance [[var_y, cov_yz], [cov_yz, var_z]] (m²) of a beam's point g = r·[0, sin β, cos β] in S
/// from its polar 1σ's (the first-order propagation of Ch.2 Eq (15)–(16), below).
Eigen::Matrix2d DetectionCovarianceYz(double range_m, double beam_angle_rad, double sigma_range_m,
                                      double sigma_angle_rad);

/// /mbes/detections: the ping's valid beams only, each with its polar measurement, 1σ's and the covariance of
/// its point g = r·[0, sin β, cos β] in S (Ch.2 Eq (15)–(16)): P_g = J P_δ Jᵀ with P_δ = diag(σ_r², σ_β²),
/// J = ∂g/∂(r, β) = [[0, 0], [sin β, r cos β], [cos β, −r sin β]], so
///   var_y = sin²β σ_r² + r² cos²β σ_β²,  var_z = cos²β σ_r² + r² sin²β σ_β²,  cov_yz = sin β cos β (σ_r² − r² σ_β²).
std::string PingDetections(const sim::MbesPing& p);

/// /laser/stripes: one mirror step's detected stripe pixels (sensors/laser_scanner/stripes.bin) as an
/// unorganised PointCloud2 in the camera frame `laser_scanner` (C: the scanner's sensor frame), stamped with
/// the exposure time, one point per detected pixel: u_px, v_px (pixel centres at integers; u from the left,
/// v from the top), intensity_dn (float32); image_index, scan_index (uint32), step (int32), the record's
/// counters on every point. An image without detection is a cloud of width 0.
std::string StripesCloud(const sim::LaserStripes& s);

/// /map/dr, /map/slam: a map PLY (x, y, z, submap) as one cloud in world_ned.
/// @throws sim::InputError when the PLY has no float x, y, z.
std::string MapCloud(const sim::PlyTable& t, sim::TimeNs stamp);

/// /gps: a fix of sensors/gps/gps.csv. A valid fix: STATUS_FIX, its latitude and longitude, altitude NaN (the
/// fix is horizontal), covariance DIAGONAL_KNOWN diag(σ_h², σ_h², 0) on (east, north, up); a dropout:
/// STATUS_NO_FIX, NaN position, covariance UNKNOWN.
std::string GpsMessage(const sim::GpsFix& f, const GeodeticOrigin& origin, double sigma_horizontal_m);

/// One /diagnostics status of a sensor whose validity changed: `name` "seatwin/<sensor>", level OK when
/// `ok`, else WARN, with the dropouts (changes to not ok) counted so far.
ros2::DiagnosticStatus SensorStatus(const std::string& sensor, bool ok, const std::string& message,
                                    std::int64_t dropouts);

/// The run's diagnostics counts (manifest.json `warnings`) as the status "seatwin/run": OK without
/// warnings, else WARN; one key/value per kind.
ros2::DiagnosticStatus RunStatus(const std::map<std::string, std::int64_t>& warnings);

}  // namespace seatwin::mcap
