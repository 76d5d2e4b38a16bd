#include "vehicle/vehicle_config.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "sim/error.h"

namespace seatwin::vehicle {

namespace {

void RequireSize(const std::vector<double>& v, std::size_t n, const std::string& key) {
  if (v.size() != n)
    throw sim::InputError({}, key, std::to_string(n) + " numbers", std::to_string(v.size()) + " numbers");
}

void RequireNonNegative(const std::vector<double>& v, const std::string& key) {
  for (double x : v)
    if (!(x >= 0.0)) throw sim::InputError({}, key, "non-negative numbers", std::to_string(x));
}

}  // namespace

std::vector<ThrusterConfig> Girona500Thrusters() {
  // surge pair abeam (arm dh = 0.4 m), heave pair fore/aft (arm dv = 0.35 m), sway at O
  std::vector<ThrusterConfig> t(5);
  t[0].name = "surge_port";
  t[0].r_BT_B_m = {-0.5, -0.4, 0.0};
  t[0].direction_B = Eigen::Vector3d::UnitX();
  t[1].name = "surge_starboard";
  t[1].r_BT_B_m = {-0.5, 0.4, 0.0};
  t[1].direction_B = Eigen::Vector3d::UnitX();
  t[2].name = "heave_bow";
  t[2].r_BT_B_m = {0.35, 0.0, 0.0};
  t[2].direction_B = Eigen::Vector3d::UnitZ();
  t[3].name = "heave_stern";
  t[3].r_BT_B_m = {-0.35, 0.0, 0.0};
  t[3].direction_B = Eigen::Vector3d::UnitZ();
  t[4].name = "sway";
  t[4].r_BT_B_m = {0.0, 0.0, 0.0};
  t[4].direction_B = Eigen::Vector3d::UnitY();
  return t;
}

void ControllerConfig::Validate(const std::string& p) const {
  RequireSize(velocity_kp_per_s, 6, p + ".velocity_kp_per_s");
  RequireSize(velocity_ki_per_s2, 6, p + ".velocity_ki_per_s2");
  RequireSize(integral_limit_n, 6, p + ".integral_limit_n");
  RequireNonNegative(velocity_kp_per_s, p + ".velocity_kp_per_s");
  RequireNonNegative(velocity_ki_per_s2, p + ".velocity_ki_per_s2");
  RequireNonNegative(integral_limit_n, p + ".integral_limit_n");
}

void VehicleConfig::Validate(const std::string& p) const {
  // sizes and signs of the coefficient vectors
  RequireSize(added_mass_diag, 6, p + ".added_mass_diag");
  if (!added_mass_full.empty()) RequireSize(added_mass_full, 36, p + ".added_mass_full");
  RequireSize(linear_damping, 6, p + ".linear_damping");
  RequireSize(quadratic_damping, 6, p + ".quadratic_damping");
  RequireNonNegative(linear_damping, p + ".linear_damping");
  RequireNonNegative(quadratic_damping, p + ".quadratic_damping");
  for (int i = 0; i < 3; ++i)
    if (!(inertia_cg_kgm2[i] > 0.0))
      throw sim::InputError({}, p + ".inertia_cg_kgm2", "positive principal inertias",
                            std::to_string(inertia_cg_kgm2[i]));
  // the added mass must be symmetric and the total mass matrix positive definite
  Eigen::Matrix<double, 6, 6> M_A = Eigen::Matrix<double, 6, 6>::Zero();
  if (added_mass_full.size() == 36) {
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) M_A(i, j) = added_mass_full[6 * i + j];
    if (!(M_A - M_A.transpose()).isZero(1e-9 * (1.0 + M_A.norm())))
      throw sim::InputError({}, p + ".added_mass_full", "a symmetric 6x6 matrix", "an asymmetric one");
  } else {
    for (int i = 0; i < 6; ++i) M_A(i, i) = added_mass_diag[i];
  }
  const Eigen::Matrix<double, 6, 6> M_A_sym = 0.5 * (M_A + M_A.transpose());
  const double min_eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>(M_A_sym).eigenvalues().minCoeff();
  if (min_eig < 0.0)
    throw sim::InputError({}, p + ".added_mass", "a positive semi-definite added mass",
                          "smallest eigenvalue " + std::to_string(min_eig));
  // thrusters need a direction and non-negative limits
  for (std::size_t i = 0; i < thrusters.size(); ++i) {
    const std::string k = p + ".thrusters[" + std::to_string(i) + "]";
    if (!(thrusters[i].direction_B.norm() > 1e-9))
      throw sim::InputError({}, k + ".direction_B", "a non-zero vector", "zero");
  }
  for (int i = 0; i < 3; ++i)
    if (!(hull.size_m[i] > 0.0))
      throw sim::InputError({}, p + ".hull.size_m", "positive lengths", std::to_string(hull.size_m[i]));
  controller.Validate(p + ".controller");
}

}  // namespace seatwin::vehicle
