#pragma once
/// @file
/// Gaussian value types N(mean, covariance) and first-order (EKF-style) propagation.

#include <Eigen/Core>

namespace seatwin::sim {

/// A Gaussian N(mean, cov) of fixed dimension N (Eigen::Dynamic allowed).
template <int N>
struct Gaussian {
  Eigen::Matrix<double, N, 1> mean;
  Eigen::Matrix<double, N, N> cov;
};

using Gaussian3 = Gaussian<3>;
using Gaussian6 = Gaussian<6>;
using GaussianX = Gaussian<Eigen::Dynamic>;

/// First-order propagation y = f(x): mean f(x̂), covariance J·P·Jᵀ with J = ∂f/∂x at x̂.
/// `f` returns the mean and fills the M×N Jacobian: `Eigen::Matrix<double,M,1> f(const VecN&, MatMN*)`.
template <int M, int N, class F>
Gaussian<M> Propagate(const Gaussian<N>& x, F&& f) {
  Eigen::Matrix<double, M, N> J;
  Gaussian<M> y;
  y.mean = f(x.mean, &J);
  y.cov = J * x.cov * J.transpose();
  y.cov = 0.5 * (y.cov + y.cov.transpose()).eval();  // keep it exactly symmetric
  return y;
}

/// Propagation through a linear map y = J·x + c (c given).
template <int M, int N>
Gaussian<M> PropagateLinear(const Gaussian<N>& x, const Eigen::Matrix<double, M, N>& J,
                            const Eigen::Matrix<double, M, 1>& c) {
  Gaussian<M> y;
  y.mean = J * x.mean + c;
  y.cov = J * x.cov * J.transpose();
  return y;
}

/// Squared Mahalanobis distance eᵀ P⁻¹ e (via LDLT). @pre P symmetric positive definite.
template <int N>
double MahalanobisSq(const Eigen::Matrix<double, N, 1>& e, const Eigen::Matrix<double, N, N>& P) {
  return e.dot(P.ldlt().solve(e));
}

}  // namespace seatwin::sim
