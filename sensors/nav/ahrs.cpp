#include "sensors/nav/ahrs.h"

#include <cmath>
#include <numbers>

#include "sim/rng.h"

namespace seatwin::sensors::nav {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}  // namespace

AhrsModel::AhrsModel(const AhrsConfig& config, std::string name)
    : config_(config), name_(std::move(name)), X_BS_(config.X_BS.ToPoseVec()) {}

AhrsState AhrsModel::InitialState(std::uint64_t seed) const {
  AhrsState s;
  sim::Rng rng(seed, sim::StreamId(name_ + ".bias"), 0);
  s.attitude_bias_rad.x() = config_.roll_pitch_bias_sigma_deg * kDeg * rng.Normal();
  s.attitude_bias_rad.y() = config_.roll_pitch_bias_sigma_deg * kDeg * rng.Normal();
  s.attitude_bias_rad.z() = config_.heading_bias_sigma_deg * kDeg * rng.Normal();
  for (int i = 0; i < 3; ++i) s.rate_bias_radps[i] = config_.angular_rate_bias_sigma_dps * kDeg * rng.Normal();
  return s;
}

AhrsMeasurement AhrsModel::Sample(const sim::TrajectorySample& truth, AhrsState* state, std::uint64_t seed,
                                  std::uint64_t index) const {
  AhrsMeasurement m;
  m.truth.t_ns = truth.t_ns;
  m.truth.index = index;
  m.sample.t_ns = truth.t_ns + sim::SecondsToNs(config_.latency_s);

  // true orientation and rate of S
  m.truth.X_WS = sim::Compound(truth.X_WB, X_BS_);
  m.truth.rpy_rad = m.truth.X_WS.tail<3>();
  const Eigen::Matrix3d R_BS = sim::RotationFromRpy(X_BS_[3], X_BS_[4], X_BS_[5]);
  m.truth.w_S_radps = R_BS.transpose() * truth.nu_B.tail<3>();

  // heading random walk over the time since the previous sample
  sim::Rng rng(seed, sim::StreamId(name_), index);
  const double n_w = rng.Normal();
  if (state->started && truth.t_ns > state->last_t_ns) {
    const double dt = sim::NsToSeconds(truth.t_ns - state->last_t_ns);
    state->heading_walk_rad += config_.heading_random_walk_deg_per_sqrt_s * kDeg * std::sqrt(dt) * n_w;
  }
  state->started = true;
  state->last_t_ns = truth.t_ns;
  m.truth.heading_walk_rad = state->heading_walk_rad;

  // white noise, biases and the walk
  const Eigen::Vector3d sigma_att(config_.roll_pitch_sigma_deg * kDeg, config_.roll_pitch_sigma_deg * kDeg,
                                  config_.heading_sigma_deg * kDeg);
  for (int i = 0; i < 3; ++i) {
    const double walk = i == 2 ? state->heading_walk_rad : 0.0;
    m.sample.rpy_rad[i] = m.truth.rpy_rad[i] + state->attitude_bias_rad[i] + walk + sigma_att[i] * rng.Normal();
  }
  m.sample.rpy_rad[0] = sim::WrapAngle(m.sample.rpy_rad[0]);
  m.sample.rpy_rad[2] = sim::WrapAngle(m.sample.rpy_rad[2]);
  const double sigma_w = config_.angular_rate_sigma_dps * kDeg;
  for (int i = 0; i < 3; ++i)
    m.sample.w_S_radps[i] = m.truth.w_S_radps[i] + state->rate_bias_radps[i] + sigma_w * rng.Normal();
  return m;
}

}  // namespace seatwin::sensors::nav
