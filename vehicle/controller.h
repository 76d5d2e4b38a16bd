#pragma once
/// @file
/// Cascaded low-level controllers: velocity references from position errors, body wrenches from velocity
/// errors (PI + damping feed-forward), for surge, sway, heave, pitch and yaw (roll is left passive: the
/// Girona 500's CG-below-CB keeps it level).
///
/// Given a reference (horizontal ground velocity v_d in W, vertical error e_z = z_ref − z, heading ψ_d):
///   ν_ref,1 = R_WBᵀ [v_d; sat(k_z e_z, w_max)],  q_ref = −k_θ θ,  r_ref = sat(k_ψ wrap(ψ_d − ψ), r_max),
///   τ_i = m_i (k_p,i e_i + ∫ k_i,i e_i dt) + d_l,i ν_ref,i + d_q,i |ν_ref,i| ν_ref,i  (+ net buoyancy on w),
/// with e_i = ν_ref,i − ν_i, m_i the diagonal of M_RB + M_A, the integral clamped to ±integral_limit_n.
/// The integrals absorb the current and any trim error. Frames: B FRD, W NED; SI units.

#include <Eigen/Core>

#include "sim/pose.h"
#include "vehicle/fossen_model.h"
#include "vehicle/vehicle_config.h"

namespace seatwin::vehicle {

/// What the guidance asks of the controllers.
struct ControlReference {
  Eigen::Vector2d v_W_mps = Eigen::Vector2d::Zero();  ///< desired horizontal ground velocity in W
  double vertical_error_m = 0.0;                      ///< z_ref − z (m, positive: go deeper)
  double heading_rad = 0.0;                           ///< desired yaw ψ_d
};

/// The controllers' evolving internals.
struct ControllerState {
  sim::Vector6d integral = sim::Vector6d::Zero();  ///< integral force per DoF (N, N·m)
  bool operator==(const ControllerState&) const = default;
};

/// Immutable controller (gains plus the model's masses and damping).
class Controller {
 public:
  Controller(const ControllerConfig& config, const FossenModel& model, const VehicleConfig& vehicle);

  /// The body velocity reference ν_ref for a reference and state.
  sim::Vector6d VelocityReference(const ControlReference& ref, const RigidBodyState& x) const;

  /// Desired body wrench τ_d (N, N·m) and the integral update over dt_s.
  sim::Vector6d Wrench(const ControlReference& ref, const RigidBodyState& x, double dt_s, ControllerState* state) const;

 private:
  ControllerConfig config_;
  sim::Vector6d mass_, kp_, ki_, limit_, d_lin_, d_quad_;
  double net_weight_n_;
};

}  // namespace seatwin::vehicle
