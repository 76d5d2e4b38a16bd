#include "sensors/laser/laser_stripes.h"

#include <cmath>
#include <utility>

#include "sim/assert.h"

namespace seatwin::sensors::laser {

namespace {
const optics::LaserScannerConfig& Validated(const optics::LaserScannerConfig& config, const std::string& key_prefix) {
  config.Validate(key_prefix);
  return config;
}
}  // namespace

optics::LaserScannerConfig BinnedScannerConfig(int factor, int rays, int step_stride, double camera_rate_hz) {
  SEATWIN_DEMAND(factor >= 1 && rays >= 2 && step_stride >= 1);
  optics::LaserScannerConfig c;
  const double f = factor, f2 = f * f;
  // the same field of view on fewer, larger pixels (pixel centres: x_binned = (x − (f − 1)/2) / f)
  optics::PinholeConfig& k = c.camera;
  k.width_px /= factor;
  k.height_px /= factor;
  k.fx_px /= f;
  k.fy_px /= f;
  k.cx_px = (k.cx_px - 0.5 * (f - 1.0)) / f;
  k.cy_px = (k.cy_px - 0.5 * (f - 1.0)) / f;
  // a binned pixel sums f² pixels: their light and ambient; read noise adds in quadrature; the charge is
  // read through the same full well and ADC (so the stripe's peak DN rises with the binning)
  c.imaging.pixel_etendue_m2_sr *= f2;
  c.imaging.ambient_e *= f2;
  c.imaging.read_noise_e *= f;
  c.laser.rays_per_line = rays;
  c.scan.step_stride = step_stride;
  c.scan.camera_rate_hz = camera_rate_hz;
  return c;
}

optics::LaserScannerConfig VehicleScannerConfig() { return BinnedScannerConfig(4, 512, 25, 25.0); }

LaserStripeModel::LaserStripeModel(const optics::LaserScannerConfig& config, const LaserStripeMount& mount,
                                   double latency_s, std::string name, const std::string& key_prefix,
                                   const Eigen::Vector2d& sigma_uv_px)
    : config_(Validated(config, key_prefix)),
      optics_(optics::BuildOptics(config_)),
      mount_(mount),
      latency_s_(latency_s),
      name_(std::move(name)),
      sigma_uv_px_(sigma_uv_px),
      detector_(PeakDetectorFromName(config_.triangulation.detector)) {
  SEATWIN_DEMAND(sigma_uv_px_.minCoeff() >= 0.0);
  for (int s = config_.scan.step_begin; s <= config_.scan.step_end; s += config_.scan.step_stride) steps_.push_back(s);
}

LaserStripesOutput LaserStripeModel::Sample(const sim::TrajectorySample& truth, const render::RayScene& scene,
                                            const LaserStripeState& /*state*/, std::uint64_t seed,
                                            std::uint64_t index) const {
  LaserStripesOutput out;
  sim::LaserStripes& rec = out.stripes;
  LaserStripesTruth& tr = out.truth;
  const std::uint64_t n = steps_.size();
  rec.t_ns = truth.t_ns + sim::SecondsToNs(latency_s_);
  rec.image_index = index;
  rec.scan_index = static_cast<std::uint32_t>(index / n);
  rec.step = steps_[static_cast<std::size_t>(index % n)];
  tr.t_ns = truth.t_ns;
  tr.image_index = index;
  tr.X_WC = sim::Compound(truth.X_WB, mount_.X_BC_true);
  // the image of this step from the true camera pose
  const StepImage img = RenderStep(config_, optics_, scene, sim::ToIsometry(tr.X_WC), rec.step, seed, index,
                                   RenderOptions{.band = true});
  tr.stats = img.stats;
  // the detector on every row; the truth of each detection from the image model's row truth
  const double threshold = config_.triangulation.detection_threshold_dn;
  for (int row = 0; row < img.height(); ++row) {
    const bool lit = std::isfinite(img.truth.column_px[static_cast<std::size_t>(row)]);
    tr.rows_with_stripe += lit;
    const RowPeak peak = DetectRowPeak(img, row, detector_, threshold);
    if (!peak.valid) {
      tr.rows_missed += lit;
      continue;
    }
    rec.u_px.push_back(static_cast<float>(peak.column_px));
    rec.v_px.push_back(static_cast<float>(row));
    rec.intensity_dn.push_back(peak.peak_dn);
    const auto r = static_cast<std::size_t>(row);
    tr.true_u_px.push_back(lit ? static_cast<float>(img.truth.column_px[r]) : 0.0f);
    tr.point_W.push_back(lit ? Eigen::Vector3f(img.truth.point_W[r].cast<float>()) : Eigen::Vector3f::Zero());
    tr.object_id.push_back(lit ? img.truth.object_id[r] : -1);
  }
  return out;
}

}  // namespace seatwin::sensors::laser
