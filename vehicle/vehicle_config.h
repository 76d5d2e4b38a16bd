#pragma once
/// @file
/// Configuration of the vehicle: rigid body, hydrodynamic coefficients, thrusters, collision hull and the
/// controller gains, in the scenario protocol of sim/config.h (`Serialize` + `Validate`).
///
/// Frames: W world (NED, metres, z down), B body (FRD: x forward, y starboard, z down) with its origin at the
/// vehicle reference point O (Fossen's CO). All body-fixed positions below are in B, metres.
///
/// Defaults describe the Girona 500 AUV (Palomer Ch.6 §3.3.1: 1.5 m long, 1 m wide, 1 m high, under
/// 200 kg, two upper flotation hulls over one heavy lower hull, so the centre of gravity sits below the
/// centre of buoyancy; 5 thrusters: 2 surge, 2 heave, 1 sway). The numbers come from the published UWSim
/// `underwater_vehicle_dynamics` g500 configuration (mass 98 kg, inertia 8 kg·m², r_G z = 0.05 m, added
/// mass 49 kg, quadratic damping 148 / 180, rotational linear damping 130, thrust coefficient
/// 6.835e-5·1500² ≈ 154 N, actuator time constant 0.2 s); everything not in that file is a stated
/// assumption. Parameter table:
/// | key | unit | default | source / meaning |
/// |---|---|---|---|
/// | rate_hz | Hz | 100 | integration rate (≥ 100 Hz for the Fossen integrator) |
/// | mass_kg | kg | 98 | UWSim g500 `mass` |
/// | inertia_cg_kgm2 | kg·m² | [8, 8, 8] | UWSim g500 `tensor` (principal, about the CG) |
/// | r_BG_B_m | m | [0, 0, 0.05] | UWSim g500 `gravity_center` (CG 5 cm below O) |
/// | r_BB_B_m | m | [0, 0, 0] | centre of buoyancy at O (assumption) |
/// | buoyancy_ratio | – | 1.0 | B / W; 1 = neutral (assumption: trimmed neutral) |
/// | gravity_mps2 | m/s² | 9.81 | UWSim g500 `g` |
/// | added_mass_diag | kg, kg·m² | [49, 49, 49, 1, 1, 1] | translations UWSim g500 `Ma`; rotations assumed (≈12 % of inertia) |
/// | added_mass_offdiag | – | [] | optional 36 numbers, full 6×6 M_A row-major (overrides the diagonal) |
/// | linear_damping | N·s/m, N·m·s | [0, 0, 0, 130, 130, 130] | UWSim g500 `damping` (sign flipped: positive = dissipative) |
/// | quadratic_damping | N·s²/m², N·m·s² | [148, 148, 148, 180, 180, 180] | UWSim g500 `quadratic_damping` |
/// | thrusters | | 5 (see Girona500Thrusters) | positions from UWSim allocation arms dh = 0.4 m, dv = 0.35 m |
/// | hull.size_m | m | [1.5, 1.0, 1.0] | collision box, Ch.6 §3.3.1 |
///
/// Equations of motion (Fossen 2011, Eq. 6.1 with current, written in Ch.2's pose-vector convention):
///   M_RB ν̇ + C_RB(ν) ν + M_A ν̇_r + C_A(ν_r) ν_r + D(ν_r) ν_r + g(η) = τ,   η̇ = J(η) ν,
/// with ν_r = ν − ν_c the velocity relative to the water, D(ν_r) = D_l + diag(d_q)·|ν_r|.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sim/config.h"

namespace seatwin::vehicle {

/// One thruster: a force along a fixed body axis at a fixed point, with a quadratic thrust curve
/// F = F_max·s·|s| for a normalised rotor state s ∈ [−1, 1] (F_max_reverse for s < 0), and a first-order
/// rotor response ṡ = (s_cmd − s)/τ.
struct ThrusterConfig {
  std::string name = "thruster";
  Eigen::Vector3d r_BT_B_m = Eigen::Vector3d::Zero();      ///< position of the thruster in B (m)
  Eigen::Vector3d direction_B = Eigen::Vector3d::UnitX();  ///< unit direction of positive thrust, in B
  double max_thrust_forward_n = 154.0;                     ///< N at s = +1 (UWSim g500: ctf·gain² = 6.835e-5·1500²)
  double max_thrust_reverse_n = 154.0;                     ///< N (magnitude) at s = −1 (UWSim g500: ctb = ctf)
  double time_constant_s = 0.2;                            ///< first-order rotor response (UWSim g500 `actuators_tau`)

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("name", &name);
    a->Visit("r_BT_B_m", &r_BT_B_m);
    a->Visit("direction_B", &direction_B);
    a->Visit("max_thrust_forward_n", &max_thrust_forward_n, sim::Range{0.0, 1e6});
    a->Visit("max_thrust_reverse_n", &max_thrust_reverse_n, sim::Range{0.0, 1e6});
    a->Visit("time_constant_s", &time_constant_s, sim::Range{0.0, 100.0});
  }
  bool operator==(const ThrusterConfig&) const = default;
};

/// The Girona 500 layout (assumption from the UWSim g500 allocation matrix: surge pair ±0.4 m
/// abeam, heave pair ±0.35 m fore/aft, one sway thruster at O; all at the height of O).
std::vector<ThrusterConfig> Girona500Thrusters();

/// Collision hull: a box centred at `center_B_m` (the Bullet shape in vehicle/physics/).
struct HullConfig {
  Eigen::Vector3d size_m{1.5, 1.0, 1.0};                 ///< full lengths along x, y, z of B (Ch.6 §3.3.1)
  Eigen::Vector3d center_B_m = Eigen::Vector3d::Zero();  ///< box centre in B
  double restitution = 0.0;  ///< normal restitution of a contact, [0, 1] (0: the vehicle stops)
  double friction = 0.3;     ///< Coulomb coefficient on the tangential velocity at contact (assumption)

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("size_m", &size_m);
    a->Visit("center_B_m", &center_B_m);
    a->Visit("restitution", &restitution, sim::Range{0.0, 1.0});
    a->Visit("friction", &friction, sim::Range{0.0, 10.0});
  }
  bool operator==(const HullConfig&) const = default;
};

/// Gains of the cascaded controllers (controller.h): position loops produce velocity references,
/// velocity loops produce forces with PI feedback plus damping feed-forward.
/// | key | unit | default | meaning |
/// |---|---|---|---|
/// | velocity_kp_per_s | 1/s | [1.5, 1.5, 1.5, –, 2, 2] | velocity loop bandwidth per DoF [u v w p q r] (times the DoF's mass) |
/// | velocity_ki_per_s2 | 1/s² | [0.4, 0.4, 0.6, –, 0.5, 0.5] | velocity loop integral gain (times mass) |
/// | integral_limit_n | N or N·m | [100, 100, 100, 0, 30, 30] | anti-windup clamp of the integral force |
/// | position_kp_per_s | 1/s | 0.4 | horizontal position / cross-track → velocity |
/// | depth_kp_per_s | 1/s | 0.6 | depth or altitude error → heave rate |
/// | heading_kp_per_s | 1/s | 0.8 | heading error → yaw rate |
/// | pitch_kp_per_s | 1/s | 1.0 | pitch error → pitch rate (pitch reference 0) |
/// | max_cross_speed_mps | m/s | 0.4 | cap of the cross-track / station-keeping velocity |
/// | max_heave_speed_mps | m/s | 0.3 | cap of the depth-rate reference |
/// | max_yaw_rate_dps | deg/s | 15 | cap of the yaw-rate reference |
/// | altimeter_rate_hz | Hz | 10 | rate of the altitude measurement used by altitude hold |
/// | line_following | – | cross_track | `cross_track` (heading along the line, sway removes e) or `los` |
/// | los_lookahead_m | m | 5 | Δ of line-of-sight guidance (course χ_d = χ_line − atan(e/Δ)) |
struct ControllerConfig {
  std::vector<double> velocity_kp_per_s{1.5, 1.5, 1.5, 0.0, 2.0, 2.0};
  std::vector<double> velocity_ki_per_s2{0.4, 0.4, 0.6, 0.0, 0.5, 0.5};
  std::vector<double> integral_limit_n{100.0, 100.0, 100.0, 0.0, 30.0, 30.0};
  double position_kp_per_s = 0.4;
  double depth_kp_per_s = 0.6;
  double heading_kp_per_s = 0.8;
  double pitch_kp_per_s = 1.0;
  double max_cross_speed_mps = 0.4;
  double max_heave_speed_mps = 0.3;
  double max_yaw_rate_dps = 15.0;
  double altimeter_rate_hz = 10.0;
  std::string line_following = "cross_track";
  double los_lookahead_m = 5.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("velocity_kp_per_s", &velocity_kp_per_s);
    a->Visit("velocity_ki_per_s2", &velocity_ki_per_s2);
    a->Visit("integral_limit_n", &integral_limit_n);
    a->Visit("position_kp_per_s", &position_kp_per_s, sim::Range{0.0, 100.0});
    a->Visit("depth_kp_per_s", &depth_kp_per_s, sim::Range{0.0, 100.0});
    a->Visit("heading_kp_per_s", &heading_kp_per_s, sim::Range{0.0, 100.0});
    a->Visit("pitch_kp_per_s", &pitch_kp_per_s, sim::Range{0.0, 100.0});
    a->Visit("max_cross_speed_mps", &max_cross_speed_mps, sim::Range{0.0, 10.0});
    a->Visit("max_heave_speed_mps", &max_heave_speed_mps, sim::Range{0.0, 10.0});
    a->Visit("max_yaw_rate_dps", &max_yaw_rate_dps, sim::Range{0.0, 360.0});
    a->Visit("altimeter_rate_hz", &altimeter_rate_hz, sim::Range{0.01, 1000.0});
    a->Visit("line_following", &line_following, sim::OneOf{{"cross_track", "los"}});
    a->Visit("los_lookahead_m", &los_lookahead_m, sim::Range{0.1, 1e4});
  }
  /// @throws sim::InputError naming `key_prefix`.<key> when a vector does not have 6 entries.
  void Validate(const std::string& key_prefix = "vehicle.controller") const;
  bool operator==(const ControllerConfig&) const = default;
};

/// The vehicle (see the file comment for the parameter table and sources).
struct VehicleConfig {
  double rate_hz = 100.0;
  double mass_kg = 98.0;
  Eigen::Vector3d inertia_cg_kgm2{8.0, 8.0, 8.0};
  Eigen::Vector3d r_BG_B_m{0.0, 0.0, 0.05};
  Eigen::Vector3d r_BB_B_m = Eigen::Vector3d::Zero();
  double buoyancy_ratio = 1.0;
  double gravity_mps2 = 9.81;
  std::vector<double> added_mass_diag{49.0, 49.0, 49.0, 1.0, 1.0, 1.0};
  std::vector<double> added_mass_full;  ///< empty, or 36 numbers (row-major, symmetric)
  std::vector<double> linear_damping{0.0, 0.0, 0.0, 130.0, 130.0, 130.0};
  std::vector<double> quadratic_damping{148.0, 148.0, 148.0, 180.0, 180.0, 180.0};
  std::vector<ThrusterConfig> thrusters = Girona500Thrusters();
  HullConfig hull;
  bool collisions = true;  ///< Bullet contact response against the scene meshes
  ControllerConfig controller;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("rate_hz", &rate_hz, sim::Range{100.0, 100000.0});
    a->Visit("mass_kg", &mass_kg, sim::Range{1e-3, 1e7});
    a->Visit("inertia_cg_kgm2", &inertia_cg_kgm2);
    a->Visit("r_BG_B_m", &r_BG_B_m);
    a->Visit("r_BB_B_m", &r_BB_B_m);
    a->Visit("buoyancy_ratio", &buoyancy_ratio, sim::Range{0.0, 10.0});
    a->Visit("gravity_mps2", &gravity_mps2, sim::Range{0.0, 100.0});
    a->Visit("added_mass_diag", &added_mass_diag);
    a->Visit("added_mass_full", &added_mass_full);
    a->Visit("linear_damping", &linear_damping);
    a->Visit("quadratic_damping", &quadratic_damping);
    a->Visit("thrusters", &thrusters);
    a->Visit("hull", &hull);
    a->Visit("collisions", &collisions);
    a->Visit("controller", &controller);
  }
  /// @throws sim::InputError naming `key_prefix`.<key> for inconsistent values (wrong vector sizes,
  /// non-positive inertia, non-symmetric or indefinite mass matrix, zero thruster direction).
  void Validate(const std::string& key_prefix = "vehicle") const;
  bool operator==(const VehicleConfig&) const = default;
};

}  // namespace seatwin::vehicle
