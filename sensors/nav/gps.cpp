#include "sensors/nav/gps.h"

#include "sim/rng.h"

namespace seatwin::sensors::nav {

GpsModel::GpsModel(const GpsConfig& config, std::string name) : config_(config), name_(std::move(name)) {}

GpsMeasurement GpsModel::Sample(const sim::TrajectorySample& truth, std::uint64_t seed, std::uint64_t index) const {
  GpsMeasurement m;
  m.truth.t_ns = truth.t_ns;
  m.truth.index = index;
  m.fix.t_ns = truth.t_ns + sim::SecondsToNs(config_.latency_s);
  // antenna position and whether it is out of the water
  m.truth.p_WA = sim::CompoundPoint(truth.X_WB, config_.r_BA_B_m);
  m.truth.submerged = m.truth.p_WA.z() > config_.max_antenna_depth_m;
  sim::Rng rng(seed, sim::StreamId(name_), index);
  m.truth.dropped = rng.Bernoulli(config_.dropout_probability);
  const double n1 = rng.Normal(), n2 = rng.Normal();
  m.fix.valid = !m.truth.submerged && !m.truth.dropped;
  if (m.fix.valid) m.fix.p_W_xy = m.truth.p_WA.head<2>() + config_.horizontal_sigma_m * Eigen::Vector2d(n1, n2);
  return m;
}

}  // namespace seatwin::sensors::nav
