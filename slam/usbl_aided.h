#pragma once
/// @file
/// USBL-aided navigation: the dead-reckoning EKF of slam/dr_ekf.h (composed, not modified) also updated with
/// USBL position fixes (`sim::UsblFix`), outliers gated with a χ² test.
///
/// ## Measurement model
/// The fix p̃_W is the transponder T (at r_BT_B in B) seen from the transceiver U (at p_WU_W), stamped when
/// the reply arrived, Δ = 2ρ̃/c + latency after the interrogation (sensors/nav/usbl.h). Predicted at the
/// record time t from the filter state x = [p η ν ω …] (slam/dr_models.h) to first order in Δ:
///   h(x) = p + R(η)·(r_BT_B − Δ·ν),   ∂h/∂p = I,  ∂h/∂η = ∂(R(η)v)/∂η at v = r_BT_B − Δν,  ∂h/∂ν = −Δ·R(η)
/// (the vehicle moved Δ·R ν since the interrogation; the lever-arm rotation over Δ is neglected).
/// `compensate_delay = false` uses Δ = 0.
///
/// ## Noise
/// From the fix's own polar coordinates (ρ, β, ε) relative to U (β from north clockwise, ε below the
/// horizontal, positive down), p = p_WU + ρ [cos ε cos β, cos ε sin β, sin ε]:
///   R = J diag((σ_ρ0 + k_ρ ρ)², σ_β², σ_ε²) Jᵀ,  J = ∂p/∂(ρ, β, ε),
/// plus `extra_sigma_m`² I. The polar coordinates are recomputed from p̃_W − p_WU_W.
///
/// ## Gating and application
/// NIS = νᵀ (H P Hᵀ + R)⁻¹ ν against χ²_{3, gate_probability}; rejected fixes leave the filter unchanged.
/// Divergence recovery: a filter that has drifted beyond its own covariance (an unmodelled DVL bias) gates
/// every fix. After `recover_after_gated` consecutive gated fixes (0 = never), the next fix that fails the
/// gate is applied anyway after inflating the position covariance by ν νᵀ + R (so it is accepted at
/// NIS ≤ 3 and pulls the state most of the way); isolated outliers never trigger it.
/// An accepted update is applied through `DeadReckoningEkf::Initialize(t, x⁺, P⁺)`, which also resets the
/// stored position (x_mb, y_mb) to the corrected one: the next o_k is the DR step from the corrected
/// position, so the fix's correction does not appear as a displacement (submaps should be built from the
/// plain DR filter, not this one).

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "sim/records.h"
#include "slam/dr_ekf.h"

namespace seatwin::slam {

/// | field | unit | default | meaning |
/// |---|---|---|---|
/// | dr | | | the dead-reckoning filter's configuration |
/// | r_BT_B_m | m | 0 | transponder lever arm in B |
/// | p_WU_W_m | m | 0 | transceiver position in W |
/// | range_sigma_m, range_sigma_fraction | m, – | 0.05, 0.001 | σ_ρ = σ_ρ0 + k_ρ ρ |
/// | bearing_sigma_rad, elevation_sigma_rad | rad | 0.3° | angular 1σ |
/// | extra_sigma_m | m | 0 | added isotropic 1σ (unmodelled errors) |
/// | latency_s | s | 0 | processing latency after the reply |
/// | sound_speed_mps | m/s | 1500 | for the travel time |
/// | compensate_delay | – | true | use the delay Δ in h(x) |
/// | gate_probability | – | 0.999 | χ²₃ gate on the NIS |
/// | recover_after_gated | – | 5 | consecutive gated fixes before divergence recovery (0 = never) |
struct UsblAidedConfig {
  DrConfig dr;
  Eigen::Vector3d r_BT_B_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_WU_W_m = Eigen::Vector3d::Zero();
  double range_sigma_m = 0.05;
  double range_sigma_fraction = 0.001;
  double bearing_sigma_rad = 0.3 * M_PI / 180.0;
  double elevation_sigma_rad = 0.3 * M_PI / 180.0;
  double extra_sigma_m = 0.0;
  double latency_s = 0.0;
  double sound_speed_mps = 1500.0;
  bool compensate_delay = true;
  double gate_probability = 0.999;
  int recover_after_gated = 5;

  std::string Validate() const;  ///< empty when valid
};

/// From the nominal calibration: `X_BS["usbl"]` translation = r_BT_B; noise["usbl"]["range_sigma_m" |
/// "range_sigma_fraction" | "bearing_rad" | "elevation_rad" | "transceiver_{x,y,z}_W_m" | "latency_s"];
/// sound speed = calib.assumed_sound_speed_mps. Missing keys keep `base`'s values. `base.dr` is used as
/// the DR configuration as given (build it with DrConfigFromCalibration).
UsblAidedConfig UsblAidedConfigFromCalibration(const sim::NominalCalibration& calib, UsblAidedConfig base = {});

/// Covariance (m²) of a fix at p_W from the polar noise figures (see the file comment).
Eigen::Matrix3d UsblFixCovariance(const Eigen::Vector3d& p_W, const UsblAidedConfig& config);

/// The measurement h(x) and its 3 × 14 Jacobian for a delay Δ (s).
Eigen::Vector3d UsblPredict(const DrState& x, const Eigen::Vector3d& r_BT_B, double delay_s,
                            Eigen::Matrix<double, 3, 14>* H);

/// Outcome of one fix.
struct UsblUpdateResult {
  bool applied = false;
  bool gated = false;      ///< rejected by the χ² test (an outlier)
  bool recovered = false;  ///< applied by divergence recovery after consecutive gated fixes
  double nis = 0.0;
  std::string reason;  ///< "applied", "invalid fix", "not initialised", "gated: NIS … > …"
};

/// The aided filter (one per vehicle, not thread-safe).
class UsblAidedFilter {
 public:
  /// @pre config.Validate() is empty.
  explicit UsblAidedFilter(const UsblAidedConfig& config);

  void Initialize(sim::TimeNs t_ns, const DrState& x, const DrMatrix& P) { dr_.Initialize(t_ns, x, P); }
  bool initialized() const { return dr_.initialized(); }
  DrUpdateResult Update(const sim::DvlSample& s) { return dr_.Update(s); }
  DrUpdateResult Update(const sim::AhrsSample& s) { return dr_.Update(s); }
  DrUpdateResult Update(const sim::DepthSample& s) { return dr_.Update(s); }
  UsblUpdateResult Update(const sim::UsblFix& fix);
  /// Per-ping pose (X_WB, P_X_WB in the result). @pre initialized().
  PingDisplacement OnPing(sim::TimeNs t_ns, std::uint64_t ping_index) { return dr_.OnPing(t_ns, ping_index); }
  PingDisplacement OnPing(const sim::MbesPing& ping) { return dr_.OnPing(ping); }

  const DeadReckoningEkf& filter() const { return dr_; }
  std::int64_t fixes_applied() const { return applied_; }
  std::int64_t fixes_gated() const { return gated_; }
  std::int64_t recoveries() const { return recoveries_; }

 private:
  UsblAidedConfig config_;
  DeadReckoningEkf dr_;
  std::int64_t applied_ = 0;
  std::int64_t gated_ = 0;
  std::int64_t recoveries_ = 0;
  int consecutive_gated_ = 0;
};

}  // namespace seatwin::slam
