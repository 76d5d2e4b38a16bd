#include "vehicle/thrusters.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace seatwin::vehicle {

ThrusterSet::ThrusterSet(const std::vector<ThrusterConfig>& thrusters) : configs_(thrusters) {
  const int n = static_cast<int>(configs_.size());
  T_.resize(6, n);
  // allocation columns t_i = [d_i; r_i × d_i]
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d d = configs_[i].direction_B;
    d.normalize();
    configs_[i].direction_B = d;
    T_.block<3, 1>(0, i) = d;
    T_.block<3, 1>(3, i) = configs_[i].r_BT_B_m.cross(d);
  }
  // pseudo-inverse by SVD, singular values below 1e-9·σ_max dropped
  if (n > 0) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(T_), Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd s = svd.singularValues();
    Eigen::VectorXd s_inv = Eigen::VectorXd::Zero(s.size());
    for (int i = 0; i < s.size(); ++i)
      if (s[i] > 1e-9 * s[0]) s_inv[i] = 1.0 / s[i];
    T_pinv_ = svd.matrixV() * s_inv.asDiagonal() * svd.matrixU().transpose();
  } else {
    T_pinv_.resize(0, 6);
  }
}

ThrusterState ThrusterSet::InitialState() const {
  ThrusterState s;
  s.rotor.assign(configs_.size(), 0.0);
  return s;
}

double ThrusterSet::ThrustCurve(std::size_t i, double s) const {
  const double f_max = s >= 0.0 ? configs_[i].max_thrust_forward_n : configs_[i].max_thrust_reverse_n;
  return f_max * s * std::abs(s);
}

double ThrusterSet::InverseCurve(std::size_t i, double f_n) const {
  const double f_max = f_n >= 0.0 ? configs_[i].max_thrust_forward_n : configs_[i].max_thrust_reverse_n;
  if (f_max <= 0.0) return 0.0;
  const double s = std::sqrt(std::min(std::abs(f_n) / f_max, 1.0));
  return f_n >= 0.0 ? s : -s;
}

std::vector<double> ThrusterSet::Allocate(const sim::Vector6d& tau_desired_B) const {
  // least-squares thrusts, then per-thruster saturation through the inverse curve
  const Eigen::VectorXd f = T_pinv_ * tau_desired_B;
  std::vector<double> cmd(configs_.size());
  for (std::size_t i = 0; i < configs_.size(); ++i) cmd[i] = InverseCurve(i, f[static_cast<int>(i)]);
  return cmd;
}

void ThrusterSet::Advance(const std::vector<double>& command, double dt_s, ThrusterState* state) const {
  for (std::size_t i = 0; i < configs_.size(); ++i) {
    const double c = std::clamp(command[i], -1.0, 1.0);
    const double tau = configs_[i].time_constant_s;
    // exact solution of ṡ = (c − s)/τ over dt (instantaneous when τ = 0)
    const double decay = tau > 0.0 ? std::exp(-dt_s / tau) : 0.0;
    state->rotor[i] = c + (state->rotor[i] - c) * decay;
  }
}

std::vector<double> ThrusterSet::Thrusts(const ThrusterState& state) const {
  std::vector<double> f(configs_.size());
  for (std::size_t i = 0; i < configs_.size(); ++i) f[i] = ThrustCurve(i, state.rotor[i]);
  return f;
}

sim::Vector6d ThrusterSet::Wrench(const ThrusterState& state) const {
  sim::Vector6d tau = sim::Vector6d::Zero();
  for (std::size_t i = 0; i < configs_.size(); ++i) tau += T_.col(static_cast<int>(i)) * ThrustCurve(i, state.rotor[i]);
  return tau;
}

}  // namespace seatwin::vehicle
