#include "vehicle/current.h"

#include <cmath>

#include "sim/error.h"
#include "sim/rng.h"

namespace seatwin::vehicle {

void CurrentConfig::Validate(const std::string& p) const {
  if (model != "depth_profile") return;
  if (profile_depth_m.empty()) throw sim::InputError({}, p + ".profile_depth_m", "at least one knot", "none");
  if (profile_depth_m.size() != profile_velocity_W_mps.size())
    throw sim::InputError({}, p + ".profile_velocity_W_mps", std::to_string(profile_depth_m.size()) + " vectors",
                          std::to_string(profile_velocity_W_mps.size()));
  for (std::size_t i = 1; i < profile_depth_m.size(); ++i)
    if (!(profile_depth_m[i] > profile_depth_m[i - 1]))
      throw sim::InputError({}, p + ".profile_depth_m", "strictly increasing depths",
                            std::to_string(profile_depth_m[i]) + " after " + std::to_string(profile_depth_m[i - 1]));
}

CurrentModel::CurrentModel(const CurrentConfig& config) : config_(config), schedule_(config.gauss_markov_rate_hz) {}

Eigen::Vector3d CurrentModel::Velocity(double z_m, const CurrentState& state) const {
  Eigen::Vector3d base = config_.velocity_W_mps;
  // piecewise-linear profile, clamped outside the knots
  if (config_.model == "depth_profile") {
    const auto& d = config_.profile_depth_m;
    const auto& v = config_.profile_velocity_W_mps;
    if (z_m <= d.front()) {
      base = v.front();
    } else if (z_m >= d.back()) {
      base = v.back();
    } else {
      std::size_t i = 1;
      while (d[i] < z_m) ++i;
      const double a = (z_m - d[i - 1]) / (d[i] - d[i - 1]);
      base = (1.0 - a) * v[i - 1] + a * v[i];
    }
  }
  return base + state.deviation_W_mps;
}

void CurrentModel::AdvanceTo(sim::TimeNs t_ns, std::uint64_t seed, CurrentState* state) const {
  if (config_.gauss_markov_sigma_mps <= 0.0) return;
  const double dt = 1.0 / config_.gauss_markov_rate_hz;
  const double phi = std::exp(-dt / config_.gauss_markov_time_constant_s);
  const double q = config_.gauss_markov_sigma_mps * std::sqrt(1.0 - phi * phi);
  // exact first-order Gauss–Markov updates, one counter-based draw set per update
  while (schedule_.TickTime(state->updates) <= t_ns) {
    sim::Rng rng(seed, sim::StreamId("current"), static_cast<std::uint64_t>(state->updates));
    // the first update draws from the stationary distribution
    const double f = state->updates == 0 ? 0.0 : phi;
    const double g = state->updates == 0 ? config_.gauss_markov_sigma_mps : q;
    for (int a = 0; a < 2; ++a) state->deviation_W_mps[a] = f * state->deviation_W_mps[a] + g * rng.Normal();
    state->deviation_W_mps[2] = 0.0;
    ++state->updates;
  }
}

}  // namespace seatwin::vehicle
