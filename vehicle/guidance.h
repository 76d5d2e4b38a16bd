#pragma once
/// @file
/// Path following over a compiled mission (mission.h): line-of-sight-style line tracking with the
/// Girona 500's sway authority, and station keeping.
///
/// On a line a → b (unit direction t, starboard normal n, length L) at horizontal position p:
///   along-track s = (p − a)·t, cross-track e = (p − a)·n,
///   v_d = U_s t − sat(k_p e, v_max) n,  U_s = min(U, 0.1 m/s + k_p·|b − p|) (slow-down at the end),
///   ψ_d = atan2(t) (along path), the bearing to a point, or a fixed heading (Leg::heading_mode),
///   z target interpolated between the ends at s/L.
/// With `line_following: los` the line is followed by line-of-sight guidance instead (Fossen 2011 §10.3.2):
///   χ_d = atan2(t) − atan(e/Δ),  v_d = U_s [cos χ_d, sin χ_d],  ψ_d = χ_d (along-path heading mode),
/// the velocity loops' integrals compensating the current so that the ground course follows χ_d.
/// The line is done when |b − p| < acceptance radius or s ≥ L. A hold drives v_d = sat(k_p (a − p), v_max)
/// for `duration_s`. Vertical targets are depths, or altitudes when the plan is in altitude mode (then
/// the vertical error uses the measured altitude: e_z = altitude − altitude_target).

#include <Eigen/Core>
#include <cstddef>
#include <optional>

#include "vehicle/controller.h"
#include "vehicle/mission.h"

namespace seatwin::vehicle {

/// Mission progress (evolving state).
struct GuidanceState {
  std::size_t leg = 0;
  double leg_elapsed_s = 0.0;
  bool complete = false;
  bool operator==(const GuidanceState&) const = default;
};

/// One guidance evaluation.
struct GuidanceOutput {
  ControlReference reference;
  bool on_line = false;           ///< following a surveyed line leg (statistics are taken there)
  double cross_track_m = 0.0;     ///< signed e on the current line
  double vertical_error_m = 0.0;  ///< depth error (z − z_ref) or altitude error (alt − alt_ref), signed
  bool vertical_valid = true;     ///< false in altitude mode without an altitude measurement
};

/// Immutable guidance for one plan.
class Guidance {
 public:
  Guidance(MissionPlan plan, const ControllerConfig& controller);

  /// The reference at the state; advances the leg when the current one is done (dt_s of elapsed time is
  /// added to the leg clock). `altitude_m` is the latest altitude measurement (altitude mode only).
  GuidanceOutput Update(const RigidBodyState& x, std::optional<double> altitude_m, double dt_s,
                        GuidanceState* state) const;

  const MissionPlan& plan() const { return plan_; }

 private:
  GuidanceOutput Evaluate(const Leg& leg, const RigidBodyState& x, std::optional<double> altitude_m,
                          double leg_elapsed_s, bool* done) const;

  MissionPlan plan_;
  double kp_;
  double v_max_;
  bool los_;
  double lookahead_m_;
};

}  // namespace seatwin::vehicle
