#include "slam/dr_ekf.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "sim/assert.h"

namespace seatwin::slam {
namespace {

double NoiseOr(const sim::NominalCalibration& c, const std::string& sensor, const std::string& key, double fallback) {
  const auto s = c.noise.find(sensor);
  if (s == c.noise.end()) return fallback;
  const auto k = s->second.find(key);
  return k == s->second.end() ? fallback : k->second;
}

bool PositiveVec(const Eigen::Vector3d& v) { return (v.array() > 0.0).all() && v.allFinite(); }

}  // namespace

std::string DrConfig::Validate() const {
  std::ostringstream err;
  if (!(max_step_s > 0.0)) err << "max_step_s must be > 0; ";
  if (!PositiveVec(sigma_dvl_mps)) err << "sigma_dvl_mps must be > 0; ";
  if (!PositiveVec(sigma_ahrs_rpy_rad)) err << "sigma_ahrs_rpy_rad must be > 0; ";
  if (!(sigma_depth_m > 0.0)) err << "sigma_depth_m must be > 0; ";
  if ((sigma_lin_accel.array() < 0.0).any() || (sigma_ang_accel.array() < 0.0).any())
    err << "process noise must be >= 0; ";
  if (initial_sigma_xy_m < 0.0 || initial_sigma_velocity_mps < 0.0 || initial_sigma_rate_radps < 0.0 ||
      !(initial_sigma_z_m > 0.0))
    err << "initial sigmas must be >= 0 (z > 0); ";
  if (!((attitude_bias_sigma_rad.array() >= 0.0).all())) err << "attitude_bias_sigma_rad must be >= 0; ";
  if (!(heading_bias_sigma_rad >= 0.0) || !(heading_random_walk_rad_per_sqrt_s >= 0.0))
    err << "heading bias and random walk must be >= 0; ";
  return err.str();
}

DrConfig DrConfigFromCalibration(const sim::NominalCalibration& c, DrConfig cfg, bool honest_attitude) {
  const auto mount = [&](const char* a, const char* b, sim::PoseVec* out) {
    if (auto it = c.X_BS.find(a); it != c.X_BS.end()) {
      *out = it->second;
    } else if (b != nullptr) {
      if (auto jt = c.X_BS.find(b); jt != c.X_BS.end()) *out = jt->second;
    }
  };
  mount("dvl", nullptr, &cfg.X_B_dvl);
  mount("ahrs", nullptr, &cfg.X_B_ahrs);
  mount("depth", "pressure", &cfg.X_B_depth);
  cfg.sigma_dvl_mps.setConstant(NoiseOr(c, "dvl", "velocity_mps", cfg.sigma_dvl_mps.x()));
  cfg.sigma_ahrs_rpy_rad.x() = NoiseOr(c, "ahrs", "roll_rad", cfg.sigma_ahrs_rpy_rad.x());
  cfg.sigma_ahrs_rpy_rad.y() = NoiseOr(c, "ahrs", "pitch_rad", cfg.sigma_ahrs_rpy_rad.y());
  cfg.sigma_ahrs_rpy_rad.z() = NoiseOr(c, "ahrs", "yaw_rad", cfg.sigma_ahrs_rpy_rad.z());
  cfg.sigma_ahrs_rate_radps.setConstant(NoiseOr(c, "ahrs", "rate_radps", cfg.sigma_ahrs_rate_radps.x()));
  cfg.sigma_depth_m = NoiseOr(c, "depth", "depth_m", NoiseOr(c, "pressure", "depth_m", cfg.sigma_depth_m));
  if (honest_attitude) {
    cfg.attitude_bias_sigma_rad.x() = NoiseOr(c, "ahrs", "roll_pitch_bias_rad", cfg.sigma_ahrs_rpy_rad.x());
    cfg.attitude_bias_sigma_rad.y() = NoiseOr(c, "ahrs", "roll_pitch_bias_rad", cfg.sigma_ahrs_rpy_rad.y());
    cfg.heading_bias_sigma_rad = NoiseOr(c, "ahrs", "heading_bias_rad", cfg.sigma_ahrs_rpy_rad.z());
    cfg.heading_random_walk_rad_per_sqrt_s = NoiseOr(c, "ahrs", "heading_random_walk_rad_per_sqrt_s", 0.0);
  }
  return cfg;
}

DeadReckoningEkf::DeadReckoningEkf(const DrConfig& config) : config_(config) {
  SEATWIN_DEMAND(config_.Validate().empty());
}

void DeadReckoningEkf::Initialize(sim::TimeNs t_ns, const DrState& x, const DrMatrix& P) {
  t_ns_ = t_init_ns_ = t_ns;
  x_ = x;
  P_ = 0.5 * (P + P.transpose());
  DrMatrix J;
  x_ = ResetStoredPosition(x_, &J);
  P_ = J * P_ * J.transpose();
  initialized_ = true;
}

bool DeadReckoningEkf::Advance(sim::TimeNs t_ns) {
  if (t_ns < t_ns_) {
    ++out_of_order_;
    return false;
  }
  PredictTo(t_ns);
  return true;
}

void DeadReckoningEkf::PredictTo(sim::TimeNs t_ns) {
  if (!initialized_ || t_ns <= t_ns_) return;
  const double total_s = sim::NsToSeconds(t_ns - t_ns_);
  const int steps = std::max(1, static_cast<int>(std::ceil(total_s / config_.max_step_s - 1e-9)));
  const double dt = total_s / steps;
  const DrMatrix Q = DrProcessNoise(config_.sigma_lin_accel, config_.sigma_ang_accel, dt);
  DrMatrix F;
  for (int i = 0; i < steps; ++i) {
    // x' = f(x), P' = F P Fᵀ + Q
    x_ = DrPredict(x_, dt, &F);
    P_ = F * P_ * F.transpose() + Q;
  }
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  t_ns_ = t_ns;
}

template <int M>
DrUpdateResult DeadReckoningEkf::ApplyUpdate(const Eigen::Matrix<double, M, 1>& nu,
                                             const Eigen::Matrix<double, M, 14>& H,
                                             const Eigen::Matrix<double, M, M>& R, double gate_chi2) {
  // innovation covariance and gate
  const Eigen::Matrix<double, M, M> S = H * P_ * H.transpose() + R;
  const Eigen::Matrix<double, M, M> S_inv = S.inverse();
  const double nis = nu.dot(S_inv * nu);
  if (gate_chi2 > 0.0 && nis > gate_chi2) return {false, nis};
  // gain and Joseph-form covariance
  const Eigen::Matrix<double, 14, M> K = P_ * H.transpose() * S_inv;
  x_ += K * nu;
  for (int i = 0; i < 3; ++i) x_(DrIndex::kAtt + i) = sim::WrapAngle(x_(DrIndex::kAtt + i));
  const DrMatrix IKH = DrMatrix::Identity() - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  return {true, nis};
}

DrUpdateResult DeadReckoningEkf::Update(const sim::DvlSample& s) {
  if (!initialized_ || !s.valid || !Advance(s.t_ns)) return {};
  Eigen::Matrix<double, 3, 14> H;
  const Eigen::Vector3d h = DvlPredict(x_, config_.X_B_dvl, &H);
  const Eigen::Vector3d nu = s.v_S - h;
  const Eigen::Matrix3d R = config_.sigma_dvl_mps.cwiseAbs2().asDiagonal();
  return ApplyUpdate<3>(nu, H, R, config_.dvl_gate_chi2);
}

DrUpdateResult DeadReckoningEkf::Update(const sim::AhrsSample& s) {
  const AhrsBodyMeasurement m = AhrsToBody(s.rpy_rad, s.w_S_radps, config_.X_B_ahrs, config_.sigma_ahrs_rpy_rad,
                                           config_.sigma_ahrs_rate_radps);
  const bool use_rates = (config_.sigma_ahrs_rate_radps.array() > 0.0).all();
  if (!initialized_) {
    // auto-initialisation from the first attitude
    DrState x = DrState::Zero();
    x.segment<2>(0) = config_.initial_xy_m;
    x.segment<3>(DrIndex::kAtt) = m.z.head<3>();
    if (use_rates) x.segment<3>(DrIndex::kAng) = m.z.tail<3>();
    DrMatrix P = DrMatrix::Zero();
    P.block<2, 2>(0, 0) = Eigen::Matrix2d::Identity() * config_.initial_sigma_xy_m * config_.initial_sigma_xy_m;
    P(2, 2) = config_.initial_sigma_z_m * config_.initial_sigma_z_m;
    P.block<3, 3>(DrIndex::kAtt, DrIndex::kAtt) = m.R.topLeftCorner<3, 3>();
    P.block<3, 3>(DrIndex::kLin, DrIndex::kLin) = Eigen::Matrix3d::Identity() * config_.initial_sigma_velocity_mps *
                                                  config_.initial_sigma_velocity_mps;
    P.block<3, 3>(DrIndex::kAng, DrIndex::kAng) = use_rates ? Eigen::Matrix3d(m.R.bottomRightCorner<3, 3>())
                                                            : Eigen::Matrix3d(Eigen::Matrix3d::Identity() *
                                                                              config_.initial_sigma_rate_radps *
                                                                              config_.initial_sigma_rate_radps);
    Initialize(s.t_ns, x, P);
    return {true, 0.0};
  }
  if (!Advance(s.t_ns)) return {};
  Eigen::Matrix<double, 6, 1> nu;
  nu.head<3>() = m.z.head<3>() - x_.segment<3>(DrIndex::kAtt);
  nu.tail<3>() = m.z.tail<3>() - x_.segment<3>(DrIndex::kAng);
  for (int i = 0; i < 3; ++i) nu(i) = sim::WrapAngle(nu(i));
  if (!use_rates) {
    Eigen::Matrix<double, 3, 14> H = Eigen::Matrix<double, 3, 14>::Zero();
    H.block<3, 3>(0, DrIndex::kAtt).setIdentity();
    return ApplyUpdate<3>(nu.head<3>(), H, m.R.topLeftCorner<3, 3>(), 0.0);
  }
  Eigen::Matrix<double, 6, 14> H = Eigen::Matrix<double, 6, 14>::Zero();
  H.block<3, 3>(0, DrIndex::kAtt).setIdentity();
  H.block<3, 3>(3, DrIndex::kAng).setIdentity();
  return ApplyUpdate<6>(nu, H, m.R, 0.0);
}

DrUpdateResult DeadReckoningEkf::Update(const sim::DepthSample& s) {
  if (!initialized_ || !Advance(s.t_ns)) return {};
  Eigen::Matrix<double, 1, 14> H;
  const double h = DepthPredict(x_, config_.X_B_depth.head<3>(), &H);
  Eigen::Matrix<double, 1, 1> nu, R;
  nu(0) = s.depth_m - h;
  R(0) = config_.sigma_depth_m * config_.sigma_depth_m;
  return ApplyUpdate<1>(nu, H, R, 0.0);
}

PingDisplacement DeadReckoningEkf::OnPing(sim::TimeNs t_ns, std::uint64_t ping_index) {
  SEATWIN_DEMAND(initialized_);
  Advance(t_ns);
  PingDisplacement d;
  d.t_ns = t_ns_;
  d.ping_index = ping_index;
  // eq. (3)–(4)
  Eigen::Matrix<double, 6, 14> Jo;
  d.o = PingDisplacementOf(x_, &Jo);
  d.P_o = Jo * P_ * Jo.transpose();
  d.X_WB = x_.head<6>();
  d.P_X_WB = P_.topLeftCorner<6, 6>();
  // the AHRS bias and heading random walk the filter cannot average (DrConfig::attitude_bias_sigma_rad,
  // heading_bias_sigma_rad), independent of its own error: on the absolute pose only
  for (int k = 0; k < 2; ++k)
    d.P_X_WB(3 + k, 3 + k) += config_.attitude_bias_sigma_rad(k) * config_.attitude_bias_sigma_rad(k);
  const double since_init_s = 1e-9 * static_cast<double>(std::max<sim::TimeNs>(0, t_ns_ - t_init_ns_));
  const double q = config_.heading_random_walk_rad_per_sqrt_s;
  d.P_X_WB(5, 5) += config_.heading_bias_sigma_rad * config_.heading_bias_sigma_rad + q * q * since_init_s;
  // eq. (5)–(6)
  DrMatrix Jr;
  x_ = ResetStoredPosition(x_, &Jr);
  P_ = Jr * P_ * Jr.transpose();
  return d;
}

}  // namespace seatwin::slam
