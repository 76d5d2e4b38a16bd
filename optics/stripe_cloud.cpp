#include "optics/stripe_cloud.h"

#include <cstdio>
#include <utility>

#include "optics/cone_family.h"
#include "optics/triangulation_covariance.h"
#include "sim/assert.h"
#include "sim/parallel_for.h"

namespace seatwin::optics {

std::vector<StepSheet> CalibrateScanSheets(const LaserScannerConfig& config, const LaserScannerOptics& optics) {
  const SheetSampling sampling{.rays = config.triangulation.fit_rays,
                               .points_per_ray = config.triangulation.fit_points_per_ray,
                               .first_m = config.triangulation.fit_first_m,
                               .spacing_m = config.triangulation.fit_spacing_m};
  const ScanConfig& scan = config.scan;
  // a calibrated description's cone family: no per-step fit (its sheets carry no plane fit: not for "plane")
  if (config.triangulation.cone_family && config.triangulation.method != "plane")
    return ConeFamilySheets(
        FromConeFamilyConfig(*config.triangulation.cone_family, optics.projector.port().geometry().normal),
        optics.projector, scan.step_begin, scan.step_end, scan.step_stride);
  std::vector<StepSheet> sheets;
  for (int s = scan.step_begin; s <= scan.step_end; s += scan.step_stride)
    sheets.push_back(CalibrateStep(optics.projector, s, sampling));
  return sheets;
}

StripeTriangulator::StripeTriangulator(const LaserScannerConfig& config, const Eigen::Vector2d& sigma_uv_px)
    : config_(config), optics_(BuildOptics(config_)), sheets_(CalibrateScanSheets(config_, optics_)) {
  SEATWIN_DEMAND(sigma_uv_px.minCoeff() >= 0.0);
  pixel_cov_px2_ = sigma_uv_px.cwiseProduct(sigma_uv_px).asDiagonal();
}

StripePoint StripeTriangulator::Triangulate(int step, const Eigen::Vector2d& uv_px) const {
  // the step's sheet: steps = begin + j·stride, j < sheets
  const ScanConfig& scan = config_.scan;
  const long long offset = static_cast<long long>(step) - scan.step_begin;
  if (offset < 0 || offset % scan.step_stride != 0) return {};
  const auto j = static_cast<std::size_t>(offset / scan.step_stride);
  if (j >= sheets_.size()) return {};
  const StepSheet& sheet = sheets_[j];
  // Σ_p = J Σ_uv Jᵀ through the cone chain (optics/triangulation_covariance.h)
  const TriangulationWithCovariance tc = TriangulateConeWithCovariance(optics_.camera, sheet, uv_px, pixel_cov_px2_);
  if (!tc.valid) return {};
  StripePoint out{.valid = true, .p_C = tc.p_C, .cov_C_m2 = tc.cov_C_m2};
  // the point itself by the configured model (the cone's is tc.p_C)
  const std::string& method = config_.triangulation.method;
  if (method != "cone") {
    const CameraRay ray = optics_.camera.PixelToWaterRay(uv_px);
    const Triangulation t = method == "plane" ? TriangulatePlane(sheet, ray.water)
                                              : TriangulateRayModel(optics_.projector, sheet.mirror, ray.water);
    if (!t.valid) return {};
    out.p_C = t.p_C;
  }
  return out;
}

namespace {

// one pixel to triangulate: where it is in the input and which scan it belongs to
struct PixelRef {
  std::size_t record, pixel;
};

}  // namespace

std::vector<ScanCloud> TriangulateScans(const StripeTriangulator& model, const std::vector<sim::LaserStripes>& records,
                                        int threads) {
  SEATWIN_DEMAND(threads >= 1);
  // every pixel once, in record order; each triangulated independently (index-owned results)
  std::vector<PixelRef> refs;
  for (std::size_t k = 0; k < records.size(); ++k) {
    if (k > 0) SEATWIN_DEMAND(records[k].image_index > records[k - 1].image_index);
    for (std::size_t i = 0; i < records[k].pixel_count(); ++i) refs.push_back({k, i});
  }
  std::vector<StripePoint> points(refs.size());
  sim::ParallelFor(threads, refs.size(), 256, [&](int, std::size_t begin, std::size_t end) {
    for (std::size_t n = begin; n < end; ++n) {
      const sim::LaserStripes& r = records[refs[n].record];
      const std::size_t i = refs[n].pixel;
      points[n] = model.Triangulate(r.step, Eigen::Vector2d(r.u_px[i], r.v_px[i]));
    }
  });
  // the valid points, one cloud per scan index
  std::vector<ScanCloud> clouds;
  for (std::size_t n = 0; n < refs.size(); ++n) {
    const sim::LaserStripes& r = records[refs[n].record];
    if (clouds.empty() || clouds.back().scan_index != r.scan_index) {
      clouds.emplace_back();
      clouds.back().scan_index = r.scan_index;
    }
    if (!points[n].valid) continue;
    ScanCloud& c = clouds.back();
    const std::size_t i = refs[n].pixel;
    c.p_C.push_back(points[n].p_C);
    c.cov_C_m2.push_back(points[n].cov_C_m2);
    c.u_px.push_back(r.u_px[i]), c.v_px.push_back(r.v_px[i]), c.intensity_dn.push_back(r.intensity_dn[i]);
    c.image.push_back(static_cast<std::int32_t>(r.image_index));
    c.step.push_back(r.step);
    c.source.emplace_back(refs[n].record, i);
  }
  return clouds;
}

sim::PlyTable ScanCloudTable(const ScanCloud& c) {
  sim::PlyTable t;
  const auto column = [&](const char* name, auto value) {
    std::vector<float> v(c.size());
    for (std::size_t n = 0; n < c.size(); ++n) v[n] = static_cast<float>(value(n));
    t.float_columns.emplace_back(name, std::move(v));
  };
  const char* xyz[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) column(xyz[k], [&](std::size_t n) { return c.p_C[n][k]; });
  t.float_columns.emplace_back("u_px", c.u_px);
  t.float_columns.emplace_back("v_px", c.v_px);
  t.float_columns.emplace_back("intensity_dn", c.intensity_dn);
  // the upper triangle of Σ_p, row by row
  const char* cov[6] = {"cov_xx", "cov_xy", "cov_xz", "cov_yy", "cov_yz", "cov_zz"};
  const int rc[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
  for (int k = 0; k < 6; ++k) column(cov[k], [&](std::size_t n) { return c.cov_C_m2[n](rc[k][0], rc[k][1]); });
  t.int_columns.emplace_back("image", c.image);
  t.int_columns.emplace_back("step", c.step);
  return t;
}

std::string ScanCloudPly(const ScanCloud& cloud) {
  return sim::PlyToBinary(ScanCloudTable(cloud), {"seatwin laser scan " + std::to_string(cloud.scan_index) +
                                                  ": points in the camera frame C of their image, metres "
                                                  "(docs/dataset.md)"});
}

std::string ScanCloudFileName(std::uint32_t scan_index) {
  char name[32];
  std::snprintf(name, sizeof name, "scan_%06u.ply", scan_index);
  return name;
}

}  // namespace seatwin::optics
