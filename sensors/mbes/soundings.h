#pragma once
/// @file
/// A ping's polar measurements as Cartesian soundings with covariance in the sensor frame S: thesis Ch.2
/// Eq (15)–(16)'s g(δ) and J_g·P_δ·J_gᵀ, for the dataset's point clouds and for estimators.
///
/// g(δ) = ρ·[0, sin β, cos β] for δ = (ρ, β); J_g = ∂g/∂(ρ, β) = [[0, 0], [sin β, ρ cos β], [cos β, −ρ sin β]];
/// P_δ = diag(σ_ρ², σ_β²) (the record's per-beam σ, range and angle errors independent).

#include <Eigen/Core>
#include <vector>

#include "sim/records.h"

namespace seatwin::sensors::mbes {

/// One sounding in S: position (m) and its 3×3 covariance (m²).
struct Sounding {
  std::size_t beam = 0;
  Eigen::Vector3d p_S = Eigen::Vector3d::Zero();
  Eigen::Matrix3d P_S = Eigen::Matrix3d::Zero();
};

/// g(δ) and its Jacobian J_g (3×2) for range ρ (m) and across-track angle β (rad).
Eigen::Vector3d PolarToSensor(double range_m, double beta_rad, Eigen::Matrix<double, 3, 2>* J = nullptr);

/// The valid beams of a ping as soundings in S (Ch.2 Eq (16)'s inner term J_g P_δ J_gᵀ).
std::vector<Sounding> PingSoundings(const sim::MbesPing& ping);

}  // namespace seatwin::sensors::mbes
