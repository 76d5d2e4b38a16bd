#pragma once
/// @file
/// Ocean current: constant or depth profile, plus an optional first-order Gauss–Markov deviation.
///
/// The current is a water velocity v_c_W (m/s, in W, NED), irrotational, entering the dynamics through the
/// relative velocity ν_r = ν − [R_WBᵀ v_c_W; 0] (fossen_model.h). Model (DAVE / UUV Simulator structure):
///   v_c_W(z, t) = base(z) + δ(t),
///   base(z) = velocity_W_mps ("constant") or linear interpolation of the profile over depth z, clamped at
///             the ends ("depth_profile"),
///   δ_{k+1} = e^(−Δt/T) δ_k + σ √(1 − e^(−2Δt/T)) n_k,  n_k ~ N(0, I₃) (exact discretisation of
///             dδ = −δ/T dt + σ √(2/T) dW; stationary σ per axis), vertical component zeroed.
/// Parameter table:
/// | key | unit | default | meaning |
/// |---|---|---|---|
/// | model | – | constant | `constant` or `depth_profile` |
/// | velocity_W_mps | m/s | [0, 0, 0] | constant current (north, east, down) |
/// | profile_depth_m | m | [] | increasing depths of the profile knots |
/// | profile_velocity_W_mps | m/s | [] | current at each knot |
/// | gauss_markov_sigma_mps | m/s | 0 | stationary 1σ of δ per horizontal axis (0: off) |
/// | gauss_markov_time_constant_s | s | 300 | correlation time T (assumption: tidal-scale variability) |
/// | gauss_markov_rate_hz | Hz | 1 | update rate of δ (held between updates) |

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/config.h"
#include "sim/time.h"

namespace seatwin::vehicle {

/// Configuration of the current field (see the file comment).
struct CurrentConfig {
  std::string model = "constant";
  Eigen::Vector3d velocity_W_mps = Eigen::Vector3d::Zero();
  std::vector<double> profile_depth_m;
  std::vector<Eigen::Vector3d> profile_velocity_W_mps;
  double gauss_markov_sigma_mps = 0.0;
  double gauss_markov_time_constant_s = 300.0;
  double gauss_markov_rate_hz = 1.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("model", &model, sim::OneOf{{"constant", "depth_profile"}});
    a->Visit("velocity_W_mps", &velocity_W_mps);
    a->Visit("profile_depth_m", &profile_depth_m);
    a->Visit("profile_velocity_W_mps", &profile_velocity_W_mps);
    a->Visit("gauss_markov_sigma_mps", &gauss_markov_sigma_mps, sim::Range{0.0, 10.0});
    a->Visit("gauss_markov_time_constant_s", &gauss_markov_time_constant_s, sim::Range{1e-3, 1e9});
    a->Visit("gauss_markov_rate_hz", &gauss_markov_rate_hz, sim::Range{1e-3, 1000.0});
  }
  /// @throws sim::InputError when the profile is empty, unsorted or of mismatched lengths.
  void Validate(const std::string& key_prefix = "current") const;
  bool operator==(const CurrentConfig&) const = default;
};

/// The evolving part of the current: the Gauss–Markov deviation and its update counter.
struct CurrentState {
  Eigen::Vector3d deviation_W_mps = Eigen::Vector3d::Zero();
  std::int64_t updates = 0;  ///< number of Gauss–Markov updates applied (the next one's Rng index)
  bool operator==(const CurrentState&) const = default;
};

/// Immutable current model.
class CurrentModel {
 public:
  /// @pre config.Validate() passed.
  explicit CurrentModel(const CurrentConfig& config);

  /// Water velocity at depth z_m (W, m/s) for the state.
  Eigen::Vector3d Velocity(double z_m, const CurrentState& state) const;

  /// Applies every Gauss–Markov update due at or before t_ns (update k at k / rate_hz), drawing from
  /// `sim::Rng(seed, StreamId("current"), k)`. No-op when σ = 0.
  void AdvanceTo(sim::TimeNs t_ns, std::uint64_t seed, CurrentState* state) const;

 private:
  CurrentConfig config_;
  sim::Schedule schedule_;
};

}  // namespace seatwin::vehicle
