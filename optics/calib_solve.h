#pragma once
/// @file
/// The one Ceres solve of the calibration steps (calib_camera_viewport, calib_laser_viewport,
/// calib_laser_in_air): Levenberg–Marquardt with the Schur complement eliminating the per-point nuisances,
/// tolerances tight enough to reach the noise-free optimum to 1e-12, one thread (deterministic), and the
/// fitted residual variance σ̂² = 2·cost / dof (Ceres's cost is ½Σr²; dof = residual degrees of freedom
/// minus free parameters), which BlockCovariance (calib_covariance.h) scales the covariance by. Included by
/// the solvers' .cpp files only: Ceres stays private to optics/.

#include <ceres/ceres.h>

#include <algorithm>
#include <string>

namespace seatwin::optics {

/// What a solve reports.
struct CalibSolveSummary {
  double final_cost = 0.0;  ///< ½Σr²
  double sigma2 = 0.0;      ///< σ̂² = 2·cost / max(1, dof)
  int iterations = 0;
  bool converged = false;
  std::string message;  ///< Ceres's brief report
};

/// Solves `problem` (at most `max_iterations` LM iterations) and estimates σ̂² with `dof` degrees of freedom.
inline CalibSolveSummary SolveCalibration(ceres::Problem* problem, int max_iterations, int dof) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = max_iterations;
  so.function_tolerance = 1e-16;
  so.parameter_tolerance = 1e-14;
  so.gradient_tolerance = 1e-20;
  so.num_threads = 1;
  ceres::Solver::Summary sum;
  ceres::Solve(so, problem, &sum);
  CalibSolveSummary out;
  out.final_cost = sum.final_cost;
  out.sigma2 = 2.0 * sum.final_cost / std::max(1, dof);
  out.iterations = static_cast<int>(sum.iterations.size()) - 1;
  out.converged = sum.termination_type == ceres::CONVERGENCE;
  out.message = sum.BriefReport();
  return out;
}

}  // namespace seatwin::optics
