#pragma once
/// @file
/// Pressure sensor: absolute pressure from depth, water density and the atmosphere, with noise and bias,
/// converted back to depth with the sensor's assumed density.
///
/// Measurement equations (S at X_BS; z_S = depth of S, W is NED with the free surface at z = 0):
///   p = p_atm + ρ g max(z_S, 0),     p̃ = p + b + σ_p n,     d̃ = (p̃ − p_atm) / (ρ_assumed g)
/// n ~ N(0, 1) from sim::Rng(seed, StreamId(name), sample index).
/// Parameter table:
/// | key | unit | default | source / meaning |
/// |---|---|---|---|
/// | rate_hz | Hz | 10 | output rate (assumption) |
/// | X_BS | pose | (0, 0, −0.4) | on the upper hull (assumption) |
/// | latency_s | s | 0 | added to the record time stamp |
/// | water_density_kgm3 | kg/m³ | 1025 | sea water (COLA2's 10.043 m/bar implies 1015) |
/// | assumed_density_kgm3 | kg/m³ | 1025 | density the sensor converts with |
/// | gravity_mps2 | m/s² | 9.81 | |
/// | atmosphere_pa | Pa | 101325 | standard atmosphere |
/// | pressure_sigma_pa | Pa | 200 | 0.01 % of a 20 bar full scale (docs/physics.md §5.3: 0.01–0.1 % FS) |
/// | bias_pa | Pa | 0 | constant offset |

#include <cstdint>
#include <string>

#include "sim/config.h"
#include "sim/records.h"
#include "sim/time.h"

namespace seatwin::sensors::nav {

/// Pressure / depth configuration (see the file comment).
struct DepthConfig {
  double rate_hz = 10.0;
  sim::PoseConfig X_BS{.translation_m = {0.0, 0.0, -0.4}, .rpy_deg = {0.0, 0.0, 0.0}};
  double latency_s = 0.0;
  double water_density_kgm3 = 1025.0;
  double assumed_density_kgm3 = 1025.0;
  double gravity_mps2 = 9.81;
  double atmosphere_pa = 101325.0;
  double pressure_sigma_pa = 200.0;
  double bias_pa = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("rate_hz", &rate_hz, sim::Range{1e-3, 10000.0});
    a->Visit("X_BS", &X_BS);
    a->Visit("latency_s", &latency_s, sim::Range{0.0, 100.0});
    a->Visit("water_density_kgm3", &water_density_kgm3, sim::Range{900.0, 1100.0});
    a->Visit("assumed_density_kgm3", &assumed_density_kgm3, sim::Range{900.0, 1100.0});
    a->Visit("gravity_mps2", &gravity_mps2, sim::Range{9.7, 9.9});
    a->Visit("atmosphere_pa", &atmosphere_pa, sim::Range{0.0, 2e5});
    a->Visit("pressure_sigma_pa", &pressure_sigma_pa, sim::Range{0.0, 1e6});
    a->Visit("bias_pa", &bias_pa, sim::Range{-1e6, 1e6});
  }
  /// The key ranges in Serialize are the whole contract; kept for a uniform config protocol.
  void Validate(const std::string& /*key_prefix*/ = "sensors.depth") const {}
  bool operator==(const DepthConfig&) const = default;
};

/// The pressure sensor has no evolving internals; the struct keeps the Sample signature uniform.
struct DepthState {
  bool operator==(const DepthState&) const = default;
};

/// Exact truth of one depth sample.
struct DepthTruth {
  sim::TimeNs t_ns = 0;
  std::uint64_t index = 0;
  sim::PoseVec X_WS = sim::PoseVec::Zero();
  double depth_m = 0.0;      ///< z of S in W
  double pressure_pa = 0.0;  ///< noise-free absolute pressure
};

struct DepthMeasurement {
  sim::DepthSample sample;
  DepthTruth truth;
};

/// The pressure / depth model (immutable).
class DepthModel {
 public:
  DepthModel(const DepthConfig& config, std::string name = "depth");
  DepthState InitialState(std::uint64_t /*seed*/) const { return {}; }
  DepthMeasurement Sample(const sim::TrajectorySample& truth, const DepthState& state, std::uint64_t seed,
                          std::uint64_t index) const;
  sim::Schedule schedule() const { return sim::Schedule(config_.rate_hz); }
  const DepthConfig& config() const { return config_; }
  const std::string& name() const { return name_; }

 private:
  DepthConfig config_;
  std::string name_;
  sim::PoseVec X_BS_;
};

}  // namespace seatwin::sensors::nav
