#pragma once
/// @file
/// The covariance of one parameter block of a solved calibration problem (the calib_*.cpp solvers' shared last
/// step): Ceres's covariance of the block at the solution (dense SVD, so a rank-deficient problem still gives
/// the pseudo-inverse), scaled by the fitted residual variance σ̂² (the residuals are in units of their
/// assumed σ = 1, so σ̂² rescales them to the observed spread). Included by the solvers' .cpp files only:
/// Ceres stays private to optics/.

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <array>
#include <utility>
#include <vector>

namespace seatwin::optics {

/// The N × N covariance of block `x` (N doubles, a parameter block of `problem`) times `sigma2` into `*out`;
/// false (and `*out` untouched) when Ceres cannot compute it.
template <int N>
bool BlockCovariance(ceres::Problem* problem, double* x, double sigma2, Eigen::Matrix<double, N, N>* out) {
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = -1;
  // only directions the problem truly lacks: a weakly observed direction held by a prior has an eigenvalue
  // ratio ~1e-14 (calib_laser_in_air: the mirror roll's 2° prior beside ρ's 1e3 m/rad), which Ceres's
  // default 1e-14 cut treats as null and so reports a σ hundreds of times too small. The SVD is of J, whose
  // singular values are accurate to ~1e-16·σ_max: a 1e-24 cut on their squared ratio is still well defined
  co.min_reciprocal_condition_number = 1e-24;
  ceres::Covariance cov(co);
  const std::vector<std::pair<const double*, const double*>> blocks{{x, x}};
  if (!cov.Compute(blocks, problem)) return false;
  std::array<double, N * N> c;
  cov.GetCovarianceBlock(x, x, c.data());
  *out = sigma2 * Eigen::Map<const Eigen::Matrix<double, N, N, Eigen::RowMajor>>(c.data());
  return true;
}

}  // namespace seatwin::optics
