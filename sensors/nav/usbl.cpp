#include "sensors/nav/usbl.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/rng.h"

namespace seatwin::sensors::nav {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}  // namespace

UsblModel::UsblModel(const UsblConfig& config, std::string name) : config_(config), name_(std::move(name)) {}

UsblMeasurement UsblModel::Sample(const sim::TrajectorySample& truth, const render::RayScene* scene,
                                  const UsblState& /*state*/, std::uint64_t seed, std::uint64_t index) const {
  UsblMeasurement m;
  UsblTruth& tr = m.truth;
  tr.t_ns = truth.t_ns;
  tr.index = index;
  // true geometry of the transponder seen from the transceiver
  tr.p_WT = sim::CompoundPoint(truth.X_WB, config_.r_BT_B_m);
  const Eigen::Vector3d d = tr.p_WT - config_.transceiver_W_m;
  tr.slant_range_m = d.norm();
  tr.bearing_rad = std::atan2(d.y(), d.x());
  tr.elevation_rad = std::atan2(d.z(), d.head<2>().norm());

  // draws in a fixed order
  sim::Rng rng(seed, sim::StreamId(name_), index);
  tr.dropped = rng.Bernoulli(config_.dropout_probability);
  tr.outlier = rng.Bernoulli(config_.outlier_probability);
  const double n_r = rng.Normal(), n_b = rng.Normal(), n_e = rng.Normal();
  const double o_r = rng.Normal(), o_b = rng.Normal(), o_e = rng.Normal();

  // acoustic path blocked by the scene
  if (config_.check_occlusion && scene != nullptr && tr.slant_range_m > 1e-9) {
    render::Ray ray;
    ray.origin_W = config_.transceiver_W_m;
    ray.dir_W = d / tr.slant_range_m;
    ray.t_max_m = tr.slant_range_m;
    tr.occluded = scene->Occluded(ray);
  }

  // noisy polar fix and its position
  sim::UsblFix& f = m.fix;
  f.t_ns = truth.t_ns + sim::SecondsToNs(2.0 * tr.slant_range_m / config_.sound_speed_mps + config_.latency_s);
  f.valid = !tr.dropped && !tr.occluded && tr.slant_range_m <= config_.max_range_m;
  f.slant_range_m = tr.slant_range_m + (config_.range_sigma_m + config_.range_sigma_fraction * tr.slant_range_m) * n_r;
  f.bearing_rad = tr.bearing_rad + config_.bearing_sigma_deg * kDeg * n_b;
  f.elevation_rad = tr.elevation_rad + config_.elevation_sigma_deg * kDeg * n_e;
  if (tr.outlier) {
    const double r = std::max(tr.slant_range_m, 1.0);
    f.slant_range_m += config_.outlier_sigma_m * o_r;
    f.bearing_rad += config_.outlier_sigma_m / r * o_b;
    f.elevation_rad += config_.outlier_sigma_m / r * o_e;
  }
  f.bearing_rad = sim::WrapAngle(f.bearing_rad);
  const double ce = std::cos(f.elevation_rad);
  f.p_W = config_.transceiver_W_m + f.slant_range_m * Eigen::Vector3d(ce * std::cos(f.bearing_rad),
                                                                      ce * std::sin(f.bearing_rad),
                                                                      std::sin(f.elevation_rad));
  if (!f.valid) {
    f.slant_range_m = f.bearing_rad = f.elevation_rad = 0.0;
    f.p_W.setZero();
  }
  return m;
}

}  // namespace seatwin::sensors::nav
