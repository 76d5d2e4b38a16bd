#pragma once
/// @file
/// USBL: slant range, bearing and elevation of the vehicle's transponder from a transceiver fixed in W
/// (e.g. under a surface vessel, attitude-compensated), with range-dependent noise, outliers, dropouts,
/// acoustic occlusion by the scene, latency, and the resulting position fix.
///
/// Geometry (W NED; T the transponder at r_BT in B, U the transceiver at p_WU):
///   Δ = p_WT − p_WU,  ρ = ‖Δ‖,  β = atan2(Δ_y, Δ_x) (from north, clockwise),  ε = atan2(Δ_z, ‖Δ_xy‖) (down +)
///   ρ̃ = ρ + (σ_ρ0 + k_ρ ρ) n_ρ,  β̃ = β + σ_β n_β,  ε̃ = ε + σ_ε n_ε,
///   with probability p_out an outlier adds o·N(0, 1) m to ρ̃ and o/ρ·N(0, 1) rad to β̃ and ε̃;
///   p̃_W = p_WU + ρ̃ [cos ε̃ cos β̃, cos ε̃ sin β̃, sin ε̃].
/// The fix is invalid when ρ > max range, when the straight path U–T is occluded by the scene, or with
/// probability p_drop. Record time: t + 2ρ/c + latency (the reply's arrival); the truth keeps t.
/// Draw order from sim::Rng(seed, StreamId(name), index): drop u, outlier u, n_ρ, n_β, n_ε, then three
/// outlier normals.
/// Parameter table (assumptions, no datasheet: docs/physics.md §5.4):
/// | key | unit | default | meaning |
/// |---|---|---|---|
/// | rate_hz | Hz | 0.5 | ping rate (USBL positioning: 0.2–1 Hz) |
/// | r_BT_B_m | m | (0, 0, −0.5) | transponder on top of the vehicle |
/// | transceiver_W_m | m | (0, 0, 1) | p_WU, 1 m below the surface |
/// | latency_s | s | 0.3 | processing delay after the reply arrives |
/// | sound_speed_mps | m/s | 1500 | for the travel time |
/// | range_sigma_m | m | 0.05 | σ_ρ0 |
/// | range_sigma_fraction | – | 0.001 | k_ρ (0.1 % of slant range) |
/// | bearing_sigma_deg, elevation_sigma_deg | deg | 0.3 | ≈ 0.5 % of slant range in position |
/// | outlier_probability | – | 0.02 | p_out |
/// | outlier_sigma_m | m | 5 | o |
/// | dropout_probability | – | 0.05 | p_drop |
/// | max_range_m | m | 1000 | |
/// | check_occlusion | bool | true | trace U → T against the scene |

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "render/ray_scene.h"
#include "sim/config.h"
#include "sim/records.h"
#include "sim/time.h"

namespace seatwin::sensors::nav {

/// USBL configuration (see the file comment).
struct UsblConfig {
  double rate_hz = 0.5;
  Eigen::Vector3d r_BT_B_m{0.0, 0.0, -0.5};
  Eigen::Vector3d transceiver_W_m{0.0, 0.0, 1.0};
  double latency_s = 0.3;
  double sound_speed_mps = 1500.0;
  double range_sigma_m = 0.05;
  double range_sigma_fraction = 0.001;
  double bearing_sigma_deg = 0.3;
  double elevation_sigma_deg = 0.3;
  double outlier_probability = 0.02;
  double outlier_sigma_m = 5.0;
  double dropout_probability = 0.05;
  double max_range_m = 1000.0;
  bool check_occlusion = true;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("rate_hz", &rate_hz, sim::Range{1e-3, 100.0});
    a->Visit("r_BT_B_m", &r_BT_B_m);
    a->Visit("transceiver_W_m", &transceiver_W_m);
    a->Visit("latency_s", &latency_s, sim::Range{0.0, 100.0});
    a->Visit("sound_speed_mps", &sound_speed_mps, sim::Range{1300.0, 1700.0});
    a->Visit("range_sigma_m", &range_sigma_m, sim::Range{0.0, 1e3});
    a->Visit("range_sigma_fraction", &range_sigma_fraction, sim::Range{0.0, 1.0});
    a->Visit("bearing_sigma_deg", &bearing_sigma_deg, sim::Range{0.0, 180.0});
    a->Visit("elevation_sigma_deg", &elevation_sigma_deg, sim::Range{0.0, 180.0});
    a->Visit("outlier_probability", &outlier_probability, sim::Range{0.0, 1.0});
    a->Visit("outlier_sigma_m", &outlier_sigma_m, sim::Range{0.0, 1e4});
    a->Visit("dropout_probability", &dropout_probability, sim::Range{0.0, 1.0});
    a->Visit("max_range_m", &max_range_m, sim::Range{0.0, 1e5});
    a->Visit("check_occlusion", &check_occlusion);
  }
  /// The key ranges in Serialize are the whole contract; kept for a uniform config protocol.
  void Validate(const std::string& /*key_prefix*/ = "sensors.usbl") const {}
  bool operator==(const UsblConfig&) const = default;
};

/// No evolving internals (kept for a uniform Sample signature).
struct UsblState {
  bool operator==(const UsblState&) const = default;
};

/// Exact truth of one USBL ping.
struct UsblTruth {
  sim::TimeNs t_ns = 0;  ///< ping time (the record is stamped at the reply's arrival + latency)
  std::uint64_t index = 0;
  Eigen::Vector3d p_WT = Eigen::Vector3d::Zero();  ///< true transponder position
  double slant_range_m = 0.0;
  double bearing_rad = 0.0;
  double elevation_rad = 0.0;
  bool occluded = false;
  bool dropped = false;
  bool outlier = false;
};

struct UsblMeasurement {
  sim::UsblFix fix;
  UsblTruth truth;
};

/// The USBL model (immutable).
class UsblModel {
 public:
  UsblModel(const UsblConfig& config, std::string name = "usbl");
  UsblState InitialState(std::uint64_t /*seed*/) const { return {}; }
  /// One ping at truth.t_ns. `scene` may be null (no occlusion test).
  UsblMeasurement Sample(const sim::TrajectorySample& truth, const render::RayScene* scene, const UsblState& state,
                         std::uint64_t seed, std::uint64_t index) const;
  sim::Schedule schedule() const { return sim::Schedule(config_.rate_hz); }
  const UsblConfig& config() const { return config_; }
  const std::string& name() const { return name_; }

 private:
  UsblConfig config_;
  std::string name_;
};

}  // namespace seatwin::sensors::nav
