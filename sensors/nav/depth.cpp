#include "sensors/nav/depth.h"

#include <algorithm>

#include "sim/rng.h"

namespace seatwin::sensors::nav {

DepthModel::DepthModel(const DepthConfig& config, std::string name)
    : config_(config), name_(std::move(name)), X_BS_(config.X_BS.ToPoseVec()) {}

DepthMeasurement DepthModel::Sample(const sim::TrajectorySample& truth, const DepthState& /*state*/, std::uint64_t seed,
                                    std::uint64_t index) const {
  DepthMeasurement m;
  m.truth.t_ns = truth.t_ns;
  m.truth.index = index;
  m.sample.t_ns = truth.t_ns + sim::SecondsToNs(config_.latency_s);
  // hydrostatic pressure at the sensor
  m.truth.X_WS = sim::Compound(truth.X_WB, X_BS_);
  m.truth.depth_m = m.truth.X_WS[2];
  const double rho_g = config_.water_density_kgm3 * config_.gravity_mps2;
  m.truth.pressure_pa = config_.atmosphere_pa + rho_g * std::max(m.truth.depth_m, 0.0);
  // noise and bias, then the sensor's own conversion
  sim::Rng rng(seed, sim::StreamId(name_), index);
  m.sample.pressure_pa = m.truth.pressure_pa + config_.bias_pa + config_.pressure_sigma_pa * rng.Normal();
  m.sample.depth_m = (m.sample.pressure_pa - config_.atmosphere_pa) /
                     (config_.assumed_density_kgm3 * config_.gravity_mps2);
  return m;
}

}  // namespace seatwin::sensors::nav
