#include "sensors/laser/laser_scan.h"

#include <cmath>
#include <cstdint>
#include <exception>

#include "optics/cone_family.h"
#include "sim/byte_sink.h"
#include "sim/ply.h"

namespace seatwin::sensors::laser {

std::vector<int> ScanSteps(const optics::ScanConfig& scan) {
  std::vector<int> steps;
  for (int s = scan.step_begin; s <= scan.step_end; s += scan.step_stride) steps.push_back(s);
  return steps;
}

std::vector<optics::StepSheet> CalibrateScan(const optics::LaserScannerConfig& config,
                                             const optics::LaserScannerOptics& optics) {
  const optics::SheetSampling sampling{.rays = config.triangulation.fit_rays,
                                       .points_per_ray = config.triangulation.fit_points_per_ray,
                                       .first_m = config.triangulation.fit_first_m,
                                       .spacing_m = config.triangulation.fit_spacing_m};
  // a calibrated description's cone family: no per-step fit (its sheets carry no plane fit: not for "plane")
  if (config.triangulation.cone_family && config.triangulation.method != "plane")
    return optics::ConeFamilySheets(
        optics::FromConeFamilyConfig(*config.triangulation.cone_family, optics.projector.port().geometry().normal),
        optics.projector, config.scan.step_begin, config.scan.step_end, config.scan.step_stride);
  std::vector<optics::StepSheet> sheets;
  for (int s : ScanSteps(config.scan)) sheets.push_back(optics::CalibrateStep(optics.projector, s, sampling));
  return sheets;
}

optics::Triangulation TriangulatePixel(const optics::LaserScannerOptics& optics, const optics::StepSheet& sheet,
                                       const Eigen::Vector2d& uv_px, const std::string& method) {
  const optics::CameraRay ray = optics.camera.PixelToWaterRay(uv_px);
  if (!ray.valid) return {};
  if (method == "plane") return optics::TriangulatePlane(sheet, ray.water);
  if (method == "ray") return optics::TriangulateRayModel(optics.projector, sheet.mirror, ray.water);
  return optics::TriangulateCone(sheet, ray.water);
}

ScanResult RunScan(const optics::LaserScannerConfig& config, const optics::LaserScannerOptics& optics,
                   const std::vector<optics::StepSheet>& sheets, const render::RayScene& scene,
                   const std::function<Eigen::Isometry3d(double t_s)>& X_WC_at, const ScanOptions& options) {
  ScanResult out;
  const PeakDetector detector = PeakDetectorFromName(config.triangulation.detector);
  const Eigen::Isometry3d X_WC0 = X_WC_at(0.0);
  for (size_t k = 0; k < sheets.size(); ++k) {
    const optics::StepSheet& sheet = sheets[k];
    // render line k at its own time and pose
    const double t = static_cast<double>(k) / config.scan.camera_rate_hz;
    const Eigen::Isometry3d X_WC = X_WC_at(t);
    // the kept images in full, the others as their band (the same detections, docs/laser.md §5.1)
    const RenderOptions render{.band = static_cast<int>(k) >= options.keep_images};
    StepImage img = RenderStep(config, optics, scene, X_WC, sheet.step, options.seed, k, render);
    ++out.lines;
    // detect per row and triangulate
    const Eigen::Isometry3d& X_place = options.compensate_motion ? X_WC : X_WC0;
    for (int row = 0; row < img.height(); ++row) {
      const RowPeak peak = DetectRowPeak(img, row, detector, config.triangulation.detection_threshold_dn);
      if (!peak.valid) {
        if (std::isfinite(img.truth.column_px[row])) ++out.rows_missed;
        continue;
      }
      ++out.rows_detected;
      const Eigen::Vector2d uv(peak.column_px, row);
      const optics::Triangulation tri = TriangulatePixel(optics, sheet, uv, config.triangulation.method);
      if (!tri.valid) {
        ++out.triangulation_failures;
        continue;
      }
      ScanPoint p;
      p.p_W = X_place * tri.p_C;
      p.uv_px = uv;
      p.step = static_cast<int>(std::lround(sheet.step));
      p.line = static_cast<int>(k);
      p.time_s = t;
      p.intensity_dn = peak.peak_dn;
      if (std::isfinite(img.truth.column_px[row])) {
        p.truth_W = img.truth.point_W[row];
        p.object_id = img.truth.object_id[row];
        p.column_error_px = peak.column_px - img.truth.column_px[row];
      } else {
        p.column_error_px = std::numeric_limits<double>::quiet_NaN();
      }
      out.points.push_back(p);
    }
    if (static_cast<int>(out.images.size()) < options.keep_images) out.images.push_back(std::move(img));
  }
  return out;
}

std::string WriteScanPly(const std::string& path, const ScanResult& scan) {
  // float64 columns (the points are sub-millimetre: float32 would round them at ~0.1 mm beyond 1 km)
  sim::PlyTable t;
  const char* doubles[] = {"x", "y", "z", "u", "v", "intensity", "true_x", "true_y", "true_z", "column_error_px"};
  const char* ints[] = {"step", "line", "object_id"};
  for (const char* n : doubles) t.double_columns.push_back({n, {}});
  for (const char* n : ints) t.int_columns.push_back({n, {}});
  for (auto& c : t.double_columns) c.second.reserve(scan.points.size());
  for (auto& c : t.int_columns) c.second.reserve(scan.points.size());
  for (const ScanPoint& p : scan.points) {
    const double d[10] = {p.p_W.x(),      p.p_W.y(),     p.p_W.z(),     p.uv_px.x(),   p.uv_px.y(),
                          p.intensity_dn, p.truth_W.x(), p.truth_W.y(), p.truth_W.z(), p.column_error_px};
    const std::int32_t i[3] = {p.step, p.line, p.object_id};
    for (int k = 0; k < 10; ++k) t.double_columns[k].second.push_back(d[k]);
    for (int k = 0; k < 3; ++k) t.int_columns[k].second.push_back(i[k]);
  }
  try {
    sim::WriteFileAtomically(path, sim::PlyToBinary(t, {"seatwin laser-line scan; frame W (NED), metres"}));
  } catch (const std::exception& e) {
    return std::string("cannot write ") + path + ": " + e.what();
  }
  return "";
}

}  // namespace seatwin::sensors::laser
