#pragma once
/// @file
/// A full scan of the laser scanner: one image per mirror step (config.scan), stripe detection per row,
/// triangulation of every detection with the configured model (cone, plane or ray), and the cloud in W
/// with its truth columns (Palomer Ch.6 §3.1; the motion compensation is the thesis's future work).
///
/// Motion: the camera pose may change during the scan (the scanner rides on the vehicle). Each image k is
/// taken at t_k = k / camera_rate_hz with pose X_WC(t_k). Without compensation the points of the whole
/// scan are placed with the pose at the scan's start (what a scanner that assumes a static platform does,
/// the source of the thesis's motion distortion); with compensation each line uses its own pose.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "optics/laser_scanner_config.h"
#include "optics/triangulation.h"
#include "render/ray_scene.h"
#include "sensors/laser/laser_image.h"

namespace seatwin::sensors::laser {

/// The steps of `config.scan`, in order.
std::vector<int> ScanSteps(const optics::ScanConfig& scan);

/// The per-step sheet models (plane and cone) of every step of the scan, from the exact ray model
/// (calibration, Ch.6 §4.1.5), sampled as config.triangulation says; from config.triangulation.cone_family
/// when the description has one (no fit; not for the "plane" method: the family has no plane fit).
std::vector<optics::StepSheet> CalibrateScan(const optics::LaserScannerConfig& config,
                                             const optics::LaserScannerOptics& optics);

/// Options of one scan.
struct ScanOptions {
  bool compensate_motion = false;
  int keep_images = 0;     ///< keep the first n rendered images (for EXR/PNG output)
  std::uint64_t seed = 1;  ///< the scenario's random_seed
};

/// One triangulated detection.
struct ScanPoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  ///< detected (column, row)
  int step = 0;
  int line = 0;         ///< index of the image in the scan
  double time_s = 0.0;  ///< t_k
  float intensity_dn = 0.0f;
  Eigen::Vector3d truth_W = Eigen::Vector3d::Zero();  ///< the lit point at the true stripe centre
  int object_id = -1;
  double column_error_px = 0.0;  ///< detected − true column
};

/// The result of a scan.
struct ScanResult {
  std::vector<ScanPoint> points;
  std::vector<StepImage> images;  ///< the kept ones
  int lines = 0, rows_detected = 0, rows_missed = 0, triangulation_failures = 0;
};

/// Runs the scan. @pre sheets = CalibrateScan(config, optics) (or the same steps).
ScanResult RunScan(const optics::LaserScannerConfig& config, const optics::LaserScannerOptics& optics,
                   const std::vector<optics::StepSheet>& sheets, const render::RayScene& scene,
                   const std::function<Eigen::Isometry3d(double t_s)>& X_WC_at, const ScanOptions& options);

/// Triangulates one detected pixel of step `sheet` with `method` ("cone", "plane" or "ray"); the point
/// in C.
optics::Triangulation TriangulatePixel(const optics::LaserScannerOptics& optics, const optics::StepSheet& sheet,
                                       const Eigen::Vector2d& uv_px, const std::string& method);

/// Writes the cloud as binary PLY through sim/ply: float64 x y z (W), u v (px), intensity, true_x true_y
/// true_z, column_error_px, then int32 step, line, object_id. @return "" or an error message.
std::string WriteScanPly(const std::string& path, const ScanResult& scan);

}  // namespace seatwin::sensors::laser
