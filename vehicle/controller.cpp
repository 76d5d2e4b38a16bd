#include "vehicle/controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace seatwin::vehicle {

namespace {

sim::Vector6d FromStd(const std::vector<double>& v) {
  sim::Vector6d out = sim::Vector6d::Zero();
  for (int i = 0; i < 6 && i < static_cast<int>(v.size()); ++i) out[i] = v[i];
  return out;
}

double Sat(double v, double limit) { return std::clamp(v, -limit, limit); }

}  // namespace

Controller::Controller(const ControllerConfig& config, const FossenModel& model, const VehicleConfig& vehicle)
    : config_(config) {
  mass_ = (model.M_RB() + model.M_A()).diagonal();
  kp_ = FromStd(config.velocity_kp_per_s);
  ki_ = FromStd(config.velocity_ki_per_s2);
  limit_ = FromStd(config.integral_limit_n);
  d_lin_ = FromStd(vehicle.linear_damping);
  d_quad_ = FromStd(vehicle.quadratic_damping);
  net_weight_n_ = model.weight_n() - model.buoyancy_n();
}

sim::Vector6d Controller::VelocityReference(const ControlReference& ref, const RigidBodyState& x) const {
  const Eigen::Matrix3d R_WB = sim::RotationFromRpy(x.X_WB[3], x.X_WB[4], x.X_WB[5]);
  // position loops → velocity references
  const double w_W = Sat(config_.depth_kp_per_s * ref.vertical_error_m, config_.max_heave_speed_mps);
  const Eigen::Vector3d v_W(ref.v_W_mps.x(), ref.v_W_mps.y(), w_W);
  sim::Vector6d nu_ref = sim::Vector6d::Zero();
  nu_ref.head<3>() = R_WB.transpose() * v_W;
  nu_ref[4] = -config_.pitch_kp_per_s * x.X_WB[4];
  const double r_max = config_.max_yaw_rate_dps * std::numbers::pi / 180.0;
  nu_ref[5] = Sat(config_.heading_kp_per_s * sim::WrapAngle(ref.heading_rad - x.X_WB[5]), r_max);
  return nu_ref;
}

sim::Vector6d Controller::Wrench(const ControlReference& ref, const RigidBodyState& x, double dt_s,
                                 ControllerState* state) const {
  const sim::Vector6d nu_ref = VelocityReference(ref, x);
  const sim::Vector6d e = nu_ref - x.nu_B;
  sim::Vector6d tau = sim::Vector6d::Zero();
  // velocity loops with damping feed-forward (roll, index 3, left passive)
  for (int i = 0; i < 6; ++i) {
    if (i == 3) continue;
    state->integral[i] = Sat(state->integral[i] + mass_[i] * ki_[i] * e[i] * dt_s, limit_[i]);
    tau[i] = mass_[i] * kp_[i] * e[i] + state->integral[i] + d_lin_[i] * nu_ref[i] +
             d_quad_[i] * std::abs(nu_ref[i]) * nu_ref[i];
  }
  // net buoyancy feed-forward, expressed in B
  const Eigen::Matrix3d R_WB = sim::RotationFromRpy(x.X_WB[3], x.X_WB[4], x.X_WB[5]);
  tau.head<3>() -= R_WB.transpose() * Eigen::Vector3d(0.0, 0.0, net_weight_n_);
  return tau;
}

}  // namespace seatwin::vehicle
