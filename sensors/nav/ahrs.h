#pragma once
/// @file
/// Attitude and heading reference system: roll, pitch, heading and angular rates of its frame S, with
/// white noise, constant biases and a heading random walk.
///
/// Measurement equations (S mounted at X_BS; R_WS = R_WB R_BS; Euler angles Z-Y-X as sim/pose.h):
///   [φ̃ θ̃ ψ̃] = rpy(R_WS) + b_att + [0, 0, w(t)] + σ_att ∘ n,    angles wrapped to (−π, π]
///   ω̃_S = R_BSᵀ ω_B + b_gyro + σ_ω n'
///   w(t_k) = w(t_{k−1}) + q √(t_k − t_{k−1}) n_w                 (heading random walk, AhrsState)
/// b_att, b_gyro are drawn once per run (InitialState, stream name + ".bias"); n, n', n_w ~ N(0, 1) from
/// sim::Rng(seed, StreamId(name), sample index), in the order n_w, n(3), n'(3).
/// Parameter table (Stonefish IMU example noise 0.1/0.1/0.5 deg, rate 0.05; docs/physics.md §5.2: typical
/// MEMS AHRS roll/pitch 0.1–0.5°, heading ≈ 1°):
/// | key | unit | default | meaning |
/// |---|---|---|---|
/// | rate_hz | Hz | 20 | output rate (assumption) |
/// | X_BS | pose | origin, level | mount |
/// | latency_s | s | 0 | added to the record time stamp |
/// | roll_pitch_sigma_deg | deg | 0.1 | white noise on roll and pitch (Stonefish) |
/// | heading_sigma_deg | deg | 0.5 | white noise on heading (Stonefish) |
/// | roll_pitch_bias_sigma_deg | deg | 0.05 | 1σ of the constant roll/pitch bias (assumption) |
/// | heading_bias_sigma_deg | deg | 0.5 | 1σ of the constant heading bias (assumption: magnetic) |
/// | heading_random_walk_deg_per_sqrt_s | deg/√s | 0.01 | q (assumption: ≈ 0.6° after one hour) |
/// | angular_rate_sigma_dps | deg/s | 0.05 | gyro white noise (Stonefish) |
/// | angular_rate_bias_sigma_dps | deg/s | 0.01 | 1σ of the constant gyro bias (assumption) |

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "sim/config.h"
#include "sim/records.h"
#include "sim/time.h"

namespace seatwin::sensors::nav {

/// AHRS configuration (see the file comment).
struct AhrsConfig {
  double rate_hz = 20.0;
  sim::PoseConfig X_BS;
  double latency_s = 0.0;
  double roll_pitch_sigma_deg = 0.1;
  double heading_sigma_deg = 0.5;
  double roll_pitch_bias_sigma_deg = 0.05;
  double heading_bias_sigma_deg = 0.5;
  double heading_random_walk_deg_per_sqrt_s = 0.01;
  double angular_rate_sigma_dps = 0.05;
  double angular_rate_bias_sigma_dps = 0.01;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("rate_hz", &rate_hz, sim::Range{1e-3, 10000.0});
    a->Visit("X_BS", &X_BS);
    a->Visit("latency_s", &latency_s, sim::Range{0.0, 100.0});
    a->Visit("roll_pitch_sigma_deg", &roll_pitch_sigma_deg, sim::Range{0.0, 90.0});
    a->Visit("heading_sigma_deg", &heading_sigma_deg, sim::Range{0.0, 180.0});
    a->Visit("roll_pitch_bias_sigma_deg", &roll_pitch_bias_sigma_deg, sim::Range{0.0, 90.0});
    a->Visit("heading_bias_sigma_deg", &heading_bias_sigma_deg, sim::Range{0.0, 180.0});
    a->Visit("heading_random_walk_deg_per_sqrt_s", &heading_random_walk_deg_per_sqrt_s, sim::Range{0.0, 10.0});
    a->Visit("angular_rate_sigma_dps", &angular_rate_sigma_dps, sim::Range{0.0, 100.0});
    a->Visit("angular_rate_bias_sigma_dps", &angular_rate_bias_sigma_dps, sim::Range{0.0, 100.0});
  }
  /// The key ranges in Serialize are the whole contract; kept for a uniform config protocol.
  void Validate(const std::string& /*key_prefix*/ = "sensors.ahrs") const {}
  bool operator==(const AhrsConfig&) const = default;
};

/// Evolving internals: constant biases and the heading random walk.
struct AhrsState {
  Eigen::Vector3d attitude_bias_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_bias_radps = Eigen::Vector3d::Zero();
  double heading_walk_rad = 0.0;
  bool started = false;
  sim::TimeNs last_t_ns = 0;
  bool operator==(const AhrsState&) const = default;
};

/// Exact truth of one AHRS sample.
struct AhrsTruth {
  sim::TimeNs t_ns = 0;
  std::uint64_t index = 0;
  sim::PoseVec X_WS = sim::PoseVec::Zero();
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();    ///< true roll, pitch, yaw of S
  Eigen::Vector3d w_S_radps = Eigen::Vector3d::Zero();  ///< true angular rate of S in S
  double heading_walk_rad = 0.0;                        ///< the random-walk error at this sample
};

struct AhrsMeasurement {
  sim::AhrsSample sample;
  AhrsTruth truth;
};

/// The AHRS model (immutable).
class AhrsModel {
 public:
  AhrsModel(const AhrsConfig& config, std::string name = "ahrs");

  /// Draws the constant biases from Rng(seed, StreamId(name + ".bias"), 0).
  AhrsState InitialState(std::uint64_t seed) const;

  /// One sample at truth.t_ns; advances the heading walk in `state`. Samples must be taken in time order.
  AhrsMeasurement Sample(const sim::TrajectorySample& truth, AhrsState* state, std::uint64_t seed,
                         std::uint64_t index) const;

  sim::Schedule schedule() const { return sim::Schedule(config_.rate_hz); }
  const AhrsConfig& config() const { return config_; }
  const std::string& name() const { return name_; }

 private:
  AhrsConfig config_;
  std::string name_;
  sim::PoseVec X_BS_;
};

}  // namespace seatwin::sensors::nav
