#pragma once
/// @file
/// GPS: a horizontal position fix of the antenna, available only when the antenna is at the surface.
///
/// Measurement equations (antenna A at r_BA in B; W NED with the surface at z = 0):
///   p_WA = X_WB ⊕ r_BA;  valid ⇔ z_A ≤ max_antenna_depth_m and not dropped (probability p_drop);
///   p̃ = p_WA,xy + σ_h [n₁, n₂]  (horizontal only; the fix's z is the true antenna depth, 0 at the surface).
/// Draws from sim::Rng(seed, StreamId(name), index): drop u, n₁, n₂. Record time t + latency.
/// The fix is reported as a `sim::GpsFix` (sim/records.h).
/// Parameter table (assumptions: a consumer GNSS receiver on a mast):
/// | key | unit | default | meaning |
/// |---|---|---|---|
/// | rate_hz | Hz | 1 | fix rate |
/// | r_BA_B_m | m | (0, 0, −0.8) | antenna on a mast above the upper hull |
/// | latency_s | s | 0.1 | |
/// | horizontal_sigma_m | m | 1.5 | per horizontal axis |
/// | max_antenna_depth_m | m | 0.0 | the antenna must be out of the water (z ≤ this) |
/// | dropout_probability | – | 0.05 | |

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "sim/config.h"
#include "sim/records.h"
#include "sim/time.h"

namespace seatwin::sensors::nav {

/// A GPS fix (position of the antenna in W; only x, y are measured): the dataset record sim::GpsFix.
using GpsFix = sim::GpsFix;

struct GpsConfig {
  double rate_hz = 1.0;
  Eigen::Vector3d r_BA_B_m{0.0, 0.0, -0.8};
  double latency_s = 0.1;
  double horizontal_sigma_m = 1.5;
  double max_antenna_depth_m = 0.0;
  double dropout_probability = 0.05;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("rate_hz", &rate_hz, sim::Range{1e-3, 100.0});
    a->Visit("r_BA_B_m", &r_BA_B_m);
    a->Visit("latency_s", &latency_s, sim::Range{0.0, 100.0});
    a->Visit("horizontal_sigma_m", &horizontal_sigma_m, sim::Range{0.0, 1e3});
    a->Visit("max_antenna_depth_m", &max_antenna_depth_m, sim::Range{-10.0, 10.0});
    a->Visit("dropout_probability", &dropout_probability, sim::Range{0.0, 1.0});
  }
  /// The key ranges in Serialize are the whole contract; kept for a uniform config protocol.
  void Validate(const std::string& /*key_prefix*/ = "sensors.gps") const {}
  bool operator==(const GpsConfig&) const = default;
};

/// Exact truth of one GPS epoch.
struct GpsTruth {
  sim::TimeNs t_ns = 0;
  std::uint64_t index = 0;
  Eigen::Vector3d p_WA = Eigen::Vector3d::Zero();
  bool submerged = false;
  bool dropped = false;
};

struct GpsMeasurement {
  GpsFix fix;
  GpsTruth truth;
};

/// The GPS has no evolving internals (an empty state, for the uniform sensor shape of sensors/sensor.h).
struct GpsState {
  bool operator==(const GpsState&) const = default;
};

/// The GPS model (immutable, no evolving internals).
class GpsModel {
 public:
  GpsModel(const GpsConfig& config, std::string name = "gps");
  GpsState InitialState(std::uint64_t /*seed*/) const { return {}; }
  GpsMeasurement Sample(const sim::TrajectorySample& truth, std::uint64_t seed, std::uint64_t index) const;
  sim::Schedule schedule() const { return sim::Schedule(config_.rate_hz); }
  const GpsConfig& config() const { return config_; }
  const std::string& name() const { return name_; }

 private:
  GpsConfig config_;
  std::string name_;
};

}  // namespace seatwin::sensors::nav
