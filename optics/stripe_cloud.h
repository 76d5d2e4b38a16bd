#pragma once
/// @file
/// Recorded stripe pixels (sim::LaserStripes, `sensors/laser_scanner/stripes.bin`) triangulated into one point
/// cloud per scan, each point with its first-order covariance from the pixel noise: the scanner's measurement
/// model applied to its raw measurement, with nothing but the scanner's description (the belief:
/// `calib/laser_scanner.yaml`) and the assumed pixel noise (`calib/nominal.json`). No rendering and no truth:
/// `seatwin run` and `seatwin slam` call the same functions on the same inputs, so their clouds are the same
/// bytes (docs/dataset.md, "laser scan clouds").
///
/// Per detection (u, v) of an image showing mirror step s (docs/laser.md §2–§3, §5.2):
///     r_w(u, v)  = the pixel's water ray (undistortion, refraction through the camera port)
///     p_C        = r_w ∩ sheet(s)           (the configured model: cone, plane or the exact ray model)
///     Σ_p        = J Σ_uv Jᵀ,  J = ∂p_C/∂(u, v) of the cone chain,  Σ_uv = diag(σ_u², σ_v²)
/// Frame C is the camera's optical frame at the detection's image (x right, y down, z forward), metres.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "optics/laser_scanner_config.h"
#include "optics/triangulation.h"
#include "sim/ply.h"
#include "sim/records.h"

namespace seatwin::optics {

/// The per-step sheet models (plane and cone) of every step of `config.scan`, in order, fitted to the exact
/// ray model as `config.triangulation` samples it (calibration, Ch.6 §4.1.5).
std::vector<StepSheet> CalibrateScanSheets(const LaserScannerConfig& config, const LaserScannerOptics& optics);

/// One triangulated detection.
struct StripePoint {
  bool valid = false;
  Eigen::Vector3d p_C = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_C_m2 = Eigen::Matrix3d::Zero();
};

/// The measurement model of one scanner: its optics and the sheets of its scan's steps, built once.
class StripeTriangulator {
 public:
  /// @param sigma_uv_px 1σ of a detection's column and row (px). @pre config.Validate() passed; σ ≥ 0
  StripeTriangulator(const LaserScannerConfig& config, const Eigen::Vector2d& sigma_uv_px);

  /// Triangulates detection `uv_px` of an image showing mirror `step`. Invalid when the step is not one of
  /// the scan's, or the pixel (or a neighbour of its Jacobian's differences) does not triangulate.
  StripePoint Triangulate(int step, const Eigen::Vector2d& uv_px) const;

  const LaserScannerConfig& config() const { return config_; }

 private:
  LaserScannerConfig config_;
  LaserScannerOptics optics_;
  std::vector<StepSheet> sheets_;
  Eigen::Matrix2d pixel_cov_px2_;
};

/// The cloud of one scan: its valid points in record order (image, then row), columns index-aligned.
struct ScanCloud {
  std::uint32_t scan_index = 0;
  std::vector<Eigen::Vector3d> p_C;
  std::vector<Eigen::Matrix3d> cov_C_m2;
  std::vector<float> u_px, v_px, intensity_dn;
  std::vector<std::int32_t> image, step;
  /// Where each point came from: (record position in the input, pixel index in that record), for truth.
  std::vector<std::pair<std::size_t, std::size_t>> source;
  std::size_t size() const { return p_C.size(); }
};

/// The clouds of every scan present in `records` (in scan order; a scan's records need not be complete), the
/// points triangulated on `threads` threads (the result does not depend on it). @pre records in
/// `image_index` order (as stripes.bin holds them); threads ≥ 1
std::vector<ScanCloud> TriangulateScans(const StripeTriangulator& model, const std::vector<sim::LaserStripes>& records,
                                        int threads = 1);

/// The cloud as the PLY table of docs/dataset.md (float32 `x y z u_px v_px intensity_dn cov_xx cov_xy cov_xz
/// cov_yy cov_yz cov_zz`, int32 `image step`).
sim::PlyTable ScanCloudTable(const ScanCloud& cloud);

/// The cloud's PLY file (binary little-endian, sim/ply.h): `ScanCloudTable` with a header comment naming the
/// frame and docs/dataset.md.
std::string ScanCloudPly(const ScanCloud& cloud);

/// "scan_000012.ply" for scan 12 (6 digits; more when the index needs them).
std::string ScanCloudFileName(std::uint32_t scan_index);

}  // namespace seatwin::optics
