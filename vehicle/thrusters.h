#pragma once
/// @file
/// Thrusters: thrust curves, saturation, first-order rotor response and thrust allocation.
///
/// Thruster i sits at r_i (in B) and pushes along the unit axis d_i (in B). Its body wrench per newton is
/// the allocation column t_i = [d_i; r_i × d_i], so τ = T f with T = [t_1 … t_n] (6×n) and f the thrusts.
/// Allocation (Fossen 2011 §12.3, unconstrained least squares): f* = T⁺ τ_d with the Moore–Penrose
/// pseudo-inverse, each f*_i then clipped to its own [−F_rev,i, F_fwd,i] (the Girona 500's DoFs are
/// decoupled thruster groups, so per-thruster clipping keeps depth control when surge saturates).
/// The rotor state s_i ∈ [−1, 1] follows the command s_cmd,i = sign(f*_i)·√(|f*_i| / F_max) with
/// ṡ = (s_cmd − s)/τ_i, integrated exactly over a step (s ← s_cmd + (s − s_cmd)·e^(−Δt/τ)); the thrust is
/// F_i = F_max·s_i·|s_i| (quadratic curve of a fixed-pitch propeller at zero advance speed).

#include <Eigen/Core>
#include <vector>

#include "sim/pose.h"
#include "vehicle/vehicle_config.h"

namespace seatwin::vehicle {

/// The rotor states (the thrusters' only evolving internals).
struct ThrusterState {
  std::vector<double> rotor;  ///< s_i ∈ [−1, 1]
  bool operator==(const ThrusterState&) const = default;
};

/// Immutable thruster geometry and curves.
class ThrusterSet {
 public:
  /// @pre every direction is non-zero (normalised here).
  explicit ThrusterSet(const std::vector<ThrusterConfig>& thrusters);

  /// All rotors at rest.
  ThrusterState InitialState() const;

  /// Per-thruster rotor commands s_cmd ∈ [−1, 1] for a desired body wrench τ_d (N, N·m).
  std::vector<double> Allocate(const sim::Vector6d& tau_desired_B) const;

  /// Advances the rotors towards `command` over dt_s (exact first-order response).
  void Advance(const std::vector<double>& command, double dt_s, ThrusterState* state) const;

  /// Thrust of each thruster (N) for the rotor states.
  std::vector<double> Thrusts(const ThrusterState& state) const;

  /// The body wrench τ = T f (N, N·m) produced by the rotor states.
  sim::Vector6d Wrench(const ThrusterState& state) const;

  /// Thrust (N) of thruster i at rotor state s.
  double ThrustCurve(std::size_t i, double s) const;

  /// Rotor state giving thrust f (inverse curve, saturated to [−1, 1]).
  double InverseCurve(std::size_t i, double f_n) const;

  const Eigen::Matrix<double, 6, Eigen::Dynamic>& allocation() const { return T_; }
  std::size_t size() const { return configs_.size(); }

 private:
  std::vector<ThrusterConfig> configs_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> T_;
  Eigen::Matrix<double, Eigen::Dynamic, 6> T_pinv_;
};

}  // namespace seatwin::vehicle
