#pragma once
/// @file
/// Central-difference Jacobians for checking analytic ones in tests.

#include <Eigen/Core>

namespace seatwin::test {

/// J(i, j) = (f(x + h e_j) − f(x − h e_j))_i / 2h. `diff(a, b)` is the difference in f's space (so angle
/// components can be wrapped); default a − b.
template <int M, int N, class F, class D>
Eigen::Matrix<double, M, N> NumericJacobian(F&& f, const Eigen::Matrix<double, N, 1>& x, D&& diff, double h = 1e-6) {
  Eigen::Matrix<double, M, N> J;
  for (int j = 0; j < N; ++j) {
    Eigen::Matrix<double, N, 1> xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    J.col(j) = diff(f(xp), f(xm)) / (2.0 * h);
  }
  return J;
}

template <int M, int N, class F>
Eigen::Matrix<double, M, N> NumericJacobian(F&& f, const Eigen::Matrix<double, N, 1>& x, double h = 1e-6) {
  return NumericJacobian<M, N>(
      f, x, [](const auto& a, const auto& b) { return (a - b).eval(); }, h);
}

}  // namespace seatwin::test
